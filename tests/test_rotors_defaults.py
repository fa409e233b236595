"""Each controller's defaults fly the paper's four experiments on MuJoCo with rotor limits
(shortened to 2 s to keep the suite quick; the README's table is the 20 s run)."""

from __future__ import annotations

from btsmc.paper import report, run_paper


def test_defaults_fly_the_paper_experiments_on_rotors():
    runs = run_paper(plant="mujoco", actuation="rotors", log=False, duration_s=2.0)
    assert len(runs) == 12
    for run in runs:
        m = run.result.metrics
        assert run.result.status == "ok", (run.experiment, run.controller, run.result.message)
        assert m["max_abs_error"]["z"] < 0.5, (run.experiment, run.controller)
    text = report(runs)
    assert "tunings: PID rotors, SMC rotors, BTSMC rotors" in text
    assert "sat. %" in text
