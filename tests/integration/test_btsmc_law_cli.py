"""The compiled BTSMC law against the same source interpreted in a child interpreter
(NUMBA_DISABLE_JIT=1): the same diagnostics and commands bit for bit over every branch of the
law (the cases are `LAW_CASES` in tests/helpers.py).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np

from tests.helpers import LAW_CASES, LAW_STEP, ROOT, fly_law_case

_CHILD = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from btsmc.controllers import btsmc_law
    from btsmc.recorders.memory import MemoryRecorder
    from btsmc.simulation import simulate
    from btsmc.sweep import scenario_with
    assert not hasattr(btsmc_law.btsmc_law, "signatures"), "NUMBA_DISABLE_JIT did not apply"
    cases = json.loads(sys.argv[1])
    out = {}
    for name, changes in cases.items():
        rec = MemoryRecorder()
        simulate(scenario_with(sys.argv[2], changes), recorders=[rec])
        out[name + ".diag"] = rec.diagnostics
        out[name + ".u"] = rec.u_cmd
    np.savez(sys.argv[3], **out)
    """
)


def test_compiled_and_interpreted_laws_agree_bit_for_bit(tmp_path):
    out = tmp_path / "interpreted.npz"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(LAW_CASES), str(LAW_STEP), str(out)],
        check=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    interpreted = np.load(out)
    for name, changes in LAW_CASES.items():
        rec = fly_law_case(changes)
        diag = interpreted[name + ".diag"]
        assert diag.shape == rec.diagnostics.shape
        assert np.array_equal(rec.diagnostics, diag), name
        assert np.array_equal(rec.u_cmd, interpreted[name + ".u"]), name
    # the event rule fired inside the run: t_a unset (-1) at first, then set
    rec = fly_law_case(LAW_CASES["sat_beta_0.3"])
    ta = rec.diagnostics[:, rec.diagnostic_names.index("phi.t_a")]
    assert ta[0] == -1.0
    assert ta[-1] > 0.0
