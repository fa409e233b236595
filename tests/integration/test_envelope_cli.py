"""The flight envelope (btsmc/envelope.py): a lost vehicle is reported lost, through the CLI."""

from __future__ import annotations

import json

import pytest

from tests.helpers import run_cli, write_scenario

PUSH = """\
disturbances:
  - {channel: z, type: step, start: 0.5, magnitude: -60.0}
"""


@pytest.mark.slow
def test_a_push_past_the_spare_thrust_is_lost_with_exit_3(tmp_path):
    """A downward push of 60 N against 43 N of full thrust: the vehicle falls, the run ends
    `lost` at the step it leaves the envelope, one line says when and why, exit 3, and the log
    is closed with the metrics up to then."""
    path = write_scenario(tmp_path, name="falls", duration=10.0)
    path.write_text(path.read_text() + PUSH)
    out = run_cli("run", str(path), "--json", "--log-dir", str(tmp_path / "logs"))
    assert out.returncode == 3, out.stderr
    result = json.loads(out.stdout)
    assert result["status"] == "lost"
    assert result["message"].startswith("t=") and "exceeds limits.speed" in result["message"]
    assert result["steps"] < 10_000  # it ended before the 10 s
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "vehicle lost: t=" in lines[0]
    report = run_cli("report", result["log"], "--json")
    assert report.returncode in (0, 3), report.stderr
    assert "lost" in report.stdout


def test_limits_are_validated_like_every_key(tmp_path):
    path = write_scenario(tmp_path, name="bad-limits")
    path.write_text(path.read_text() + "limits: {z_error: -1}\n")
    out = run_cli("validate", str(path))
    assert out.returncode == 2
    assert "limits.z_error" in out.stderr and "> 0" in out.stderr
    path.write_text(path.read_text().replace("z_error: -1", "z_eror: 1"))
    out = run_cli("validate", str(path))
    assert out.returncode == 2 and "limits.z_eror" in out.stderr


def test_sweep_counts_lost_cases_and_compare_names_the_plant(tmp_path):
    """`sweep` counts the lost cases apart; `compare` says which plant's run was lost."""
    base = write_scenario(tmp_path, name="push", duration=3.0)
    base.write_text(base.read_text() + PUSH)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"version: 1\nname: push-sweep\nbase: {base.name}\n"
        "grid:\n  disturbances[0].magnitude: [-1.0, -60.0]\n"
    )
    out = run_cli("sweep", str(sweep), "--engine", "pool", "--jobs", "1", "--json",
                  "--out", str(tmp_path / "out"), "--no-plot")  # fmt: skip
    assert out.returncode == 3, out.stderr
    summary = json.loads(out.stdout.splitlines()[-1])
    assert (summary["cases"], summary["failed"], summary["lost"]) == (2, 1, 1)
    assert "case 1 lost: t=" in out.stderr
    comp = run_cli("compare", str(base), "--json", "--no-log")
    assert comp.returncode == 3, comp.stderr
    assert json.loads(comp.stdout)["status"] == "lost"
    assert "plant's run lost: t=" in comp.stderr
