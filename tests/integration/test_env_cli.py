"""btsmc.env's side-by-side example (examples/policy_vs_btsmc.py), run as a program: it scores
BTSMC as `btsmc run`'s loop does.
"""

from __future__ import annotations

import os

from btsmc.loop import build, run
from btsmc.scenario import load_scenario
from tests.helpers import ROOT


def test_the_side_by_side_example_scores_btsmc_as_btsmc_run_does() -> None:
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "policy_vs_btsmc.py"), "--duration", "0.3"],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MUJOCO_GL": "disable"},
    )
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line.split() for line in done.stdout.splitlines()[2:]}
    assert set(rows) == {"policy", "btsmc"}
    scenario = load_scenario(ROOT / "scenarios" / "btsmc_rotors_step.yaml").derive(duration=0.3)
    rmse = run(build(scenario)).metrics["rmse"]
    assert [float(v) for v in rows["btsmc"][3:]] == [
        round(rmse[c], 5) for c in ("phi", "theta", "psi", "z")
    ]
    assert float(rows["policy"][1]) < 0.0  # a return: a negative cost
