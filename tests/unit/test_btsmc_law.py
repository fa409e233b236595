"""The compiled BTSMC law (btsmc/controllers/btsmc_law.py) against the same source interpreted.

numba compiles the law; NUMBA_DISABLE_JIT=1 runs the very same Python. The two must give the same
diagnostics and commands bit for bit, over every branch the law has: beta = 1/2 (the exact sign)
and beta < 1/2 (the linear core), sign, sat and tanh switching, the event rule for t_a and a
fixed t_a, the barrier after t_a.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from btsmc.controllers import btsmc_law
from btsmc.recorders.memory import MemoryRecorder
from btsmc.sim import simulate
from btsmc.sweep import scenario_with
from tests.helpers import ROOT

STEP = ROOT / "scenarios" / "paper_step.yaml"
CASES = {
    "sign_beta_half": {"duration": 0.6, "timestep": 0.0005},
    "sat_beta_0.3": {
        "duration": 0.6,
        "timestep": 0.0005,
        "controller.params.beta": 0.3,
        "controller.params.switching": "sat",
    },
    "tanh_fixed_ta": {
        "duration": 0.6,
        "timestep": 0.0005,
        "controller.params.beta": 0.4,
        "controller.params.switching": "tanh",
        "controller.params.t_a": 0.2,
        "controller.params.gravity_feedforward": True,
        # the barrier's guarded gain throws the vehicle out of the flight envelope at 0.26 s;
        # this case is about the law's branches, so the envelope is opened wide
        "limits.rate": 1e3,
        "limits.speed": 1e3,
        "limits.z_error": 1e4,
        "limits.attitude_error": 1e4,
        "limits.tilt_deg": 180.0,
    },
}

_CHILD = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from btsmc.controllers import btsmc_law
    from btsmc.recorders.memory import MemoryRecorder
    from btsmc.sim import simulate
    from btsmc.sweep import scenario_with
    assert not hasattr(btsmc_law.btsmc_law, "signatures"), "NUMBA_DISABLE_JIT did not apply"
    cases = json.loads(sys.argv[1])
    out = {}
    for name, changes in cases.items():
        rec = MemoryRecorder()
        simulate(scenario_with(sys.argv[2], changes), [rec])
        out[name + ".diag"] = rec.diagnostics
        out[name + ".u"] = rec.u_cmd
    np.savez(sys.argv[3], **out)
    """
)


def _run(changes: dict) -> MemoryRecorder:
    rec = MemoryRecorder()
    result = simulate(scenario_with(STEP, changes), [rec])
    assert result.status == "ok", result.message
    return rec


def test_the_law_is_compiled_in_a_normal_run():
    _run(CASES["sign_beta_half"])
    assert btsmc_law.btsmc_law.signatures, "btsmc_law ran without being compiled"


def test_compiled_and_interpreted_laws_agree_bit_for_bit(tmp_path):
    out = tmp_path / "interpreted.npz"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(CASES), str(STEP), str(out)],
        check=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    interpreted = np.load(out)
    for name, changes in CASES.items():
        rec = _run(changes)
        diag = interpreted[name + ".diag"]
        assert diag.shape == rec.diagnostics.shape
        assert np.array_equal(rec.diagnostics, diag), name
        assert np.array_equal(rec.u_cmd, interpreted[name + ".u"]), name
    # the event rule fired inside the run: t_a unset (-1) at first, then set
    rec = _run(CASES["sat_beta_0.3"])
    ta = rec.diagnostics[:, rec.diagnostic_names.index("phi.t_a")]
    assert ta[0] == -1.0
    assert ta[-1] > 0.0


@pytest.mark.parametrize(
    ("e", "p", "core"), [(0.3, 0.4, 1e-3), (-2e-4, 0.4, 1e-3), (0.0, 0.0, 0.0)]
)
def test_sig_power_is_the_same_compiled_and_interpreted(e, p, core):
    assert btsmc_law.sig_power(e, p, core) == btsmc_law.sig_power.py_func(e, p, core)
