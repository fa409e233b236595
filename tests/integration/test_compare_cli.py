"""`btsmc compare` through the CLI: JSON with open and closed loop for both plants, options,
the amplitude sweep, bad input, and the one MCAP file holding both runs.
"""

from __future__ import annotations

import json

import pytest
import yaml

from btsmc.compare import (
    DIVERGENCE_CHANNELS,
)
from tests.helpers import (
    ROOT,
    first_messages,
    json_lines,
    plot_paths,
    resolve_plot_path,
    run_cli,
    sine_file,
    write_scenario,
)


def test_cli_json_has_open_and_closed_loop_for_both_plants(tmp_path):
    path = sine_file(tmp_path)
    figs = tmp_path / "figs"
    proc = run_cli("compare", str(path), "--json", "--no-log", "--figures", str(figs))
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    assert out["scenario"] == "cmp-sine" and out["controller"] == "pid"
    assert out["actuation"] == "ideal" and out["status"] == "ok"
    for part in ("open_loop", "closed_loop"):
        assert {"analytic", "mujoco"} <= set(out[part])
    for target, source in (("analytic", "mujoco"), ("mujoco", "analytic")):
        o = out["open_loop"][target]
        assert o["source"] == source and o["replayed"] == "u" and o["samples"] == 500
        assert set(o["divergence"]) == set(DIVERGENCE_CHANNELS)
        for d in o["divergence"].values():
            assert d["max_abs"] >= d["rms"] >= 0.0
    for plant in ("analytic", "mujoco"):
        c = out["closed_loop"][plant]
        assert c["status"] == "ok" and c["steps"] == 500
        assert set(c["metrics"]["rmse"]) == {"phi", "theta", "psi", "z"}
    assert set(out["rmse_relative_difference"]) == {"phi", "theta", "psi", "z"}
    for name in ("open-loop", "closed-loop", "xy"):
        png = figs / f"compare-cmp-sine-{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert proc.stderr == ""


def test_cli_options_override_the_file(tmp_path):
    path = sine_file(tmp_path, duration=0.2)
    proc = run_cli(
        "compare", str(path), "--json", "--no-log", "--actuation", "rotors", "--controller", "smc"
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["actuation"] == "rotors" and out["controller"] == "smc"
    assert out["open_loop"]["analytic"]["replayed"] == "omega_sq"


def test_cli_readable_report_names_both_directions(tmp_path):
    proc = run_cli("compare", str(sine_file(tmp_path, duration=0.2)), "--no-log")
    assert proc.returncode == 0, proc.stderr
    assert "closed loop" in proc.stdout
    assert "mujoco's u1..u4 replayed on analytic" in proc.stdout
    assert "analytic's u1..u4 replayed on mujoco" in proc.stdout
    lines = proc.stdout.splitlines()
    heads = [i for i, line in enumerate(lines) if line.startswith("channel ")]
    assert len(heads) == 3  # the closed-loop table and both open-loop ones, each with units
    for i in heads:
        assert lines[i].split()[1] == "unit"
        units = {line.split()[0]: line.split()[1] for line in lines[i + 1 : i + 5]}
        assert units == {"phi": "rad", "theta": "rad", "psi": "rad", "z": "m"}


def test_cli_amplitude_sweep(tmp_path):
    path = sine_file(tmp_path, duration=0.2)
    figs = tmp_path / "figs"
    proc = run_cli(
        "compare",
        str(path),
        "--json",
        "--no-log",
        "--amplitudes",
        "0.05,0.5",
        "--figures",
        str(figs),
    )
    assert proc.returncode == 0, proc.stderr
    lines = json_lines(proc.stdout)
    assert len(lines) == 3
    assert [r["amplitude"] for r in lines[:2]] == [0.05, 0.5]
    for r in lines[:2]:
        assert {"analytic", "mujoco"} <= set(r["open_loop"]) and "closed_loop" in r
    summary = lines[2]
    assert summary["sweep"]["amplitudes"] == [0.05, 0.5]
    assert "first_divergent_amplitude" in summary
    assert (figs / "compare-cmp-sine-amplitude-sweep.png").is_file()
    table = (figs / "compare-cmp-sine-amplitude-sweep.md").read_text()
    assert table.count("\n") == 4  # header, rule, two rows


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--amplitudes", "0.1,abc"], "--amplitudes: 'abc' is not a number"),
        (["--amplitudes", "0.1,-1"], "must be a positive amplitude"),
    ],
)
def test_cli_bad_amplitudes_exit_2(tmp_path, args, needle):
    proc = run_cli("compare", str(sine_file(tmp_path)), "--no-log", *args)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()]
    assert needle in proc.stderr and proc.stdout == ""


def test_cli_sweep_of_a_scenario_without_sines_is_bad_input(tmp_path):
    path = write_scenario(tmp_path, duration=0.2)
    proc = run_cli("compare", str(path), "--no-log", "--amplitudes")
    assert proc.returncode == 2
    assert str(path) in proc.stderr and "no attitude channel has a sine" in proc.stderr


def test_cli_bad_scenario_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("version: 1\nname: x\n")
    proc = run_cli("compare", str(bad), "--json")
    assert proc.returncode == 2 and proc.stdout == ""
    assert str(bad) in proc.stderr


def test_one_mcap_holds_both_runs_under_plant_prefixes(tmp_path):
    from btsmc.logread import read_logs, run_prefixes

    path = sine_file(tmp_path, duration=0.3)
    path.write_text(path.read_text() + "log: {rate: 100}\n")  # every 10th control step
    logs = tmp_path / "logs"
    proc = run_cli("compare", str(path), "--json", "--log-dir", str(logs), "--controller", "smc")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    files = sorted(logs.glob("*.mcap"))
    assert [str(f) for f in files] == [out["log"]]
    assert files[0].name.startswith("cmp-sine_smc_compare_ideal_")
    assert run_prefixes(files[0]) == ["/mujoco", "/analytic"]  # PLANTS order
    for run in read_logs(files[0]):
        plant = run.prefix[1:]
        # the metadata describes the run as logged: its plant, the --controller, the log rate
        text = yaml.safe_load(run.info.scenario_text)
        assert text["plant"] == plant and text["controller"]["type"] == "smc"
        assert text["log"]["rate"] == 100 and run.info.sample_period_s == pytest.approx(0.01)
        assert len(run.data.t) == 30  # 300 control steps, logged at 100 Hz
        assert run.data.t[1] == pytest.approx(0.01)
        logged = run.summary_metrics["rmse"]
        for c, v in out["closed_loop"][plant]["metrics"]["rmse"].items():
            assert logged[c] == pytest.approx(v, rel=1e-12)


def test_compare_layout_is_the_single_layout_doubled_and_resolves_on_a_compare_log(tmp_path):
    from btsmc.compare.layout import COMPARE_LAYOUT, SINGLE_LAYOUT, compare_layout

    single = json.loads(SINGLE_LAYOUT.read_text(encoding="utf-8"))
    committed = json.loads(COMPARE_LAYOUT.read_text(encoding="utf-8"))
    assert committed == compare_layout(single)  # regenerate: python -m btsmc.compare.layout
    paths = plot_paths(committed)
    assert any(p.startswith("/mujoco/") for p in paths)
    assert any(p.startswith("/analytic/") for p in paths)
    three_d = next(c for k, c in committed["configById"].items() if k.startswith("3D!"))
    assert three_d["followTf"] == "mujoco/base_link"

    path = sine_file(tmp_path, duration=0.15)
    with path.open("a", encoding="utf-8") as f:  # a windy run: its /quad/wind plots resolve too
        f.write("wind: {mean: [3.0, 0.0, 0.0]}\n")
    logs = str(tmp_path / "logs")
    proc = run_cli("compare", str(path), "--json", "--controller", "btsmc", "--log-dir", logs)
    assert proc.returncode == 0, proc.stderr
    first = first_messages(json.loads(proc.stdout)["log"])
    for topic in three_d["topics"]:
        assert topic in {c.topic for c in _channels(json.loads(proc.stdout)["log"])}
    # /quad/position is logged only by a run that flies a position path: a compare of one
    assert not any(t.endswith("/quad/position") for t in first)
    path_run = tmp_path / "path_run.yaml"
    text = (ROOT / "scenarios" / "rotors_figure8.yaml").read_text(encoding="utf-8")
    path_run.write_text(
        text.replace("duration: 20.0", "duration: 0.05").replace(
            "timestep: 0.0001", "timestep: 0.001"
        )
    )
    proc = run_cli("compare", str(path_run), "--json", "--log-dir", logs)
    assert proc.returncode == 0, proc.stderr
    first.update(first_messages(json.loads(proc.stdout)["log"]))
    sensed = ("/quad/estimate.", "/quad/imu.")  # logged only with sensors (docs/sensing.md)
    for p in paths:
        if any(s in p for s in sensed):
            continue
        value = resolve_plot_path(first, p)
        assert isinstance(value, float | bool), p


def _channels(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return list(make_reader(f).get_summary().channels.values())


def test_cli_log_dir_that_is_a_file_is_bad_input(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run_cli("compare", str(sine_file(tmp_path)), "--log-dir", str(blocker))
    assert proc.returncode == 2 and proc.stdout == ""
    assert "--log-dir" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
