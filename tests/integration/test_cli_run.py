"""`btsmc run` and `btsmc validate` through the real CLI in a subprocess."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.helpers import run_cli, write_scenario

JSON_KEYS = {
    "scenario",
    "plant",
    "actuation",
    "controller",
    "status",
    "log",
    "steps",
    "wall_s",
    "metrics",
}


def test_run_json_prints_one_object_per_run(tmp_path):
    a = write_scenario(tmp_path, name="a", duration=0.5)
    b = write_scenario(tmp_path, name="b", duration=0.5, plant="analytic", actuation="ideal")
    proc = run_cli("run", str(a), str(b), "--json", "--no-log")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 2
    runs = [json.loads(line) for line in lines]
    assert [r["scenario"] for r in runs] == ["a", "b"]
    assert [(r["plant"], r["actuation"]) for r in runs] == [
        ("mujoco", "rotors"),
        ("analytic", "ideal"),
    ]
    for r in runs:
        assert set(r) >= JSON_KEYS
        assert r["status"] == "ok" and r["steps"] == 500 and r["controller"] == "pid"
        assert r["log"] is None
        for metric in ("rmse", "max_abs_error", "final_abs_error"):
            assert set(r["metrics"][metric]) == {"phi", "theta", "psi", "z"}
    assert proc.stderr == ""  # no progress bar into a pipe


@pytest.mark.parametrize("option", [("--plant", "analytic"), ("--actuation", "ideal")])
def test_options_override_the_file(tmp_path, option):
    path = write_scenario(tmp_path, duration=0.2)
    proc = run_cli("run", str(path), "--json", "--no-log", *option)
    assert proc.returncode == 0, proc.stderr
    run = json.loads(proc.stdout)
    assert run[option[0].removeprefix("--")] == option[1]


def test_readable_table(tmp_path):
    path = write_scenario(tmp_path, duration=0.2)
    proc = run_cli("run", str(path), "--no-log")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "test-step: plant=mujoco actuation=rotors controller=pid status=ok steps=200" in out
    for channel in ("phi", "theta", "psi", "z"):
        assert any(line.split()[:1] == [channel] for line in out.splitlines())
    assert "rmse" in out and "max_abs_error" in out and "final_abs_error" in out


def test_the_table_has_units_and_the_summary_the_log_s_size(tmp_path):
    path = write_scenario(tmp_path, duration=0.2)
    proc = run_cli("run", str(path), "--log-dir", str(tmp_path / "logs"))
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[1].split()[:3] == ["channel", "unit", "rmse"] and "rmse [unit]" in lines[1]
    units = {line.split()[0]: line.split()[1] for line in lines[2:6]}
    assert units == {"phi": "rad", "theta": "rad", "psi": "rad", "z": "m"}
    log = Path(next(x for x in lines if x.startswith("log: ")).removeprefix("log: "))
    size = next(x for x in lines if x.startswith("log size: ")).removeprefix("log size: ")
    number, unit = size.split()
    scale = {"B": 1, "kB": 1e3, "MB": 1e6}[unit]
    last_digit = scale * (0.1 if unit == "MB" else 1.0)  # MB with one decimal, the others none
    assert abs(float(number) * scale - log.stat().st_size) <= 0.5 * last_digit


def test_a_bad_file_does_not_stop_the_others(tmp_path):
    good = write_scenario(tmp_path, name="good", duration=0.2)
    bad = tmp_path / "bad.yaml"
    bad.write_text(good.read_text().replace("type: step, value: 0.18", "type: sin, value: 0.18"))
    logs = tmp_path / "logs"
    proc = run_cli("run", str(bad), str(good), "--log-dir", str(logs), "--json")
    assert proc.returncode == 2  # bad input is the worst of the two
    assert proc.stderr.strip() == (
        f"{bad}:10: references.phi.type: unknown reference type 'sin' "
        "(expected one of: constant, ramp, sine, step)"
    )
    (run,) = (json.loads(line) for line in proc.stdout.splitlines())  # the good file ran
    assert run["scenario"] == "good" and run["status"] == "ok"
    assert [p.name for p in logs.iterdir()] == [Path(run["log"]).name]


def test_validate_reports_each_file(tmp_path):
    good = write_scenario(tmp_path, name="good")
    proc = run_cli("validate", str(good))
    assert proc.returncode == 0
    assert proc.stdout.startswith(f"{good}: ok")


def test_live_on_a_busy_port_is_bad_input(tmp_path):
    import socket

    path = write_scenario(tmp_path, duration=0.2)
    logs = tmp_path / "logs"
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = run_cli("run", str(path), "--live", "--live-port", str(port), "--log-dir", str(logs))
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"btsmc run: --live-port: cannot serve on 127.0.0.1:{port} (Address already in use)"
    )
    assert "Traceback" not in proc.stderr and not logs.exists()
