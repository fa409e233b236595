"""`btsmc paper` through the CLI: its JSON lines, logs, figures, tables and bad input."""

from __future__ import annotations

import pytest

from btsmc import CHANNELS
from tests.helpers import json_lines, run_cli


@pytest.mark.slow
def test_cli_paper_json_logs_and_figures(tmp_path):
    figures, logs = tmp_path / "figs", tmp_path / "logs"
    proc = run_cli(
        "paper",
        "--log-dir",
        str(logs),
        "--json",
        "--duration",
        "0.2",
        "--timestep",
        "0.001",
        "--figures",
        str(figures),
    )
    assert proc.returncode == 0, proc.stderr
    lines = json_lines(proc.stdout)
    assert len(lines) == 12
    seen = {(o["scenario"], o["controller"]) for o in lines}
    assert seen == {
        (e, c)
        for e in ("paper-step", "paper-step-disturbed", "paper-sine", "paper-sine-disturbed")
        for c in ("pid", "smc", "btsmc")
    }
    for o in lines:
        assert set(o) >= {"scenario", "plant", "actuation", "controller", "status", "log"}
        assert (o["plant"], o["actuation"], o["status"], o["steps"]) == (
            "analytic",
            "ideal",
            "ok",
            200,
        )
        m = o["metrics"]
        assert set(m) >= {"rmse", "max_abs_error", "control_effort", "chattering"}
        assert set(m["saturation_share"]) == {"any_rotor"}
        steps = o["scenario"].startswith("paper-step")
        assert set(m["overshoot"]) == (set(CHANNELS) if steps else set())
    written = sorted(logs.glob("*.mcap"))
    assert len(written) == 12
    assert sorted(o["log"] for o in lines) == [str(p) for p in written]
    pngs = sorted(p.name for p in figures.glob("*.png"))
    assert len(pngs) == 16 and "paper-step_tracking.png" in pngs
    assert "paper-sine_tracking_zoom.png" in pngs
    assert all((figures / p).stat().st_size > 10_000 for p in pngs)


def test_cli_paper_tables_and_bad_input(tmp_path):
    proc = run_cli(
        "paper", "--no-log", "--plant", "mujoco", "--actuation", "rotors", "--duration", "0.1",
        "--timestep", "0.001",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "plant=mujoco actuation=rotors" in out
    assert "RMSE, paper-step (paper's Table 2" in out
    assert "RMSE, paper-sine (paper's Table 3" in out
    assert "[0.01028, x" in out and "[0.19168, x" in out  # the paper's BTSMC cells
    assert "saturated" in out and "further metrics, paper-sine-disturbed" in out
    bad = run_cli("paper", "--no-log", "--duration", "-1")
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        "btsmc paper: --duration: must be a positive number, not -1.0"
    ]
