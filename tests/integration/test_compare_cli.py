"""`btsmc compare`, the analytic model against MuJoCo: the divergence numbers, the amplitude sweep, the CLI contract."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from btsmc.compare import (
    DIVERGENCE_CHANNELS,
    NoSineReference,
    Sweep,
    SweepRow,
    divergence,
    rmse_relative_difference,
    with_attitude_amplitude,
)
from btsmc.scenario import SineRef, load_scenario
from tests.helpers import run_cli, sine_file, write_scenario


def test_divergence_numbers():
    t = np.arange(5) * 0.1
    a = np.zeros((5, 6))
    b = np.zeros((5, 6))
    b[:, 0] = [0.0, 0.005, 0.02, -0.03, 0.0]  # phi: crosses 0.01 at t = 0.2
    b[:, 3] = 0.004  # z: never crosses
    div = divergence(t, a, b, threshold=0.01)
    assert set(div) == set(DIVERGENCE_CHANNELS)
    assert div["phi"]["max_abs"] == pytest.approx(0.03)
    assert div["phi"]["rms"] == pytest.approx(math.sqrt((0.005**2 + 0.02**2 + 0.03**2) / 5))
    assert div["phi"]["t_exceed"] == pytest.approx(0.2)
    assert div["z"]["t_exceed"] is None and div["z"]["rms"] == pytest.approx(0.004)
    # a replay that stopped early is compared over the samples it has
    short = divergence(t, a[:2], b, threshold=0.01)
    assert short["phi"]["max_abs"] == pytest.approx(0.005)


def test_relative_rmse_difference():
    a = {"rmse": {"phi": 0.1, "theta": 0.2, "psi": 0.0, "z": 0.0}}
    m = {"rmse": {"phi": 0.11, "theta": 0.1, "psi": 0.0, "z": 1.0}}
    rel = rmse_relative_difference(a, m)
    assert rel["phi"] == pytest.approx(0.1) and rel["theta"] == pytest.approx(0.5)
    assert rel["psi"] == 0.0 and rel["z"] == math.inf


def test_amplitude_is_set_on_attitude_sines_only(tmp_path):
    s = load_scenario(sine_file(tmp_path))
    t = with_attitude_amplitude(s, 0.05)
    refs = t.spec.references
    for c in ("phi", "theta", "psi"):
        r = getattr(refs, c)
        assert isinstance(r, SineRef) and r.amplitude == 0.05
    assert refs.theta.phase == pytest.approx(math.pi / 2) and refs.psi.omega == 1.0
    assert refs.z == s.spec.references.z
    assert t.name == "cmp-sine-a0p05"
    assert t.references()(0.0).value[1] == pytest.approx(0.05)  # theta = 0.05 cos(0)
    text = yaml.safe_load(t.text)  # the text describes the changed scenario
    assert text["name"] == "cmp-sine-a0p05" and text["references"]["psi"]["amplitude"] == 0.05
    assert text["references"]["z"] == {"type": "ramp", "slope": 0.2}
    step = load_scenario(write_scenario(tmp_path))
    with pytest.raises(NoSineReference):
        with_attitude_amplitude(step, 0.1)


def test_first_divergent_amplitude_is_the_smallest_past_the_limit():
    class Fake:
        def __init__(self, rel):
            self._rel = rel

        def rmse_relative_difference(self):
            return self._rel

    rows = [
        SweepRow(0.5, Fake({"phi": 0.2, "theta": 0.0, "psi": 0.0, "z": 0.0})),  # type: ignore[arg-type]
        SweepRow(0.1, Fake({"phi": 0.01, "theta": 0.0, "psi": 0.0, "z": 0.0})),  # type: ignore[arg-type]
        SweepRow(0.3, Fake({"phi": 0.09, "theta": 0.0, "psi": 0.12, "z": 0.0})),  # type: ignore[arg-type]
    ]
    sweep = Sweep(scenario=None, rows=rows, limit=0.1)  # type: ignore[arg-type]
    assert sweep.first_divergent_amplitude() == 0.3
    assert sweep.first_divergent_amplitude(("phi",)) == 0.5
    assert sweep.first_divergent_amplitude(("theta",)) is None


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
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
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
    from mcap.reader import make_reader
    from mcap_ros1.decoder import DecoderFactory

    from btsmc.compare.layout import COMPARE_LAYOUT, SINGLE_LAYOUT, compare_layout

    single = json.loads(SINGLE_LAYOUT.read_text(encoding="utf-8"))
    committed = json.loads(COMPARE_LAYOUT.read_text(encoding="utf-8"))
    assert committed == compare_layout(single)  # regenerate: python -m btsmc.compare.layout
    paths = [
        p["value"]
        for pid, cfg in committed["configById"].items()
        if pid.startswith("Plot!")
        for p in cfg["paths"]
    ]
    assert any(p.startswith("/mujoco/") for p in paths)
    assert any(p.startswith("/analytic/") for p in paths)
    three_d = next(c for k, c in committed["configById"].items() if k.startswith("3D!"))
    assert three_d["followTf"] == "mujoco/base_link"

    path = sine_file(tmp_path, duration=0.15)
    logs = str(tmp_path / "logs")
    proc = run_cli("compare", str(path), "--json", "--controller", "btsmc", "--log-dir", logs)
    assert proc.returncode == 0, proc.stderr
    first: dict[str, object] = {}
    decoder = DecoderFactory()
    with open(json.loads(proc.stdout)["log"], "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.topic not in first and channel.message_encoding == "ros1":
                first[channel.topic] = decoder.decoder_for("ros1", schema)(message.data)
    for topic in three_d["topics"]:
        assert topic in {c.topic for c in _channels(json.loads(proc.stdout)["log"])}
    for p in paths:
        topic = max((t for t in first if p.startswith(t + ".")), key=len, default=None)
        assert topic is not None, f"{p}: no such topic in the compare log"
        value = first[topic]
        for part in p[len(topic) + 1 :].split("."):
            assert hasattr(value, part), f"{p}: no field {part!r}"
            value = getattr(value, part)
        assert isinstance(value, float | bool), p


def _channels(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return list(make_reader(f).get_summary().channels.values())


def test_noisy_disturbances_replay_draw_for_draw(tmp_path):
    from btsmc.compare import compare, replay
    from btsmc.plants import make_plant

    path = sine_file(tmp_path, duration=0.3)
    path.write_text(
        path.read_text()
        + "  - {channel: theta, type: noise, std: 0.02}\n  - {channel: z, type: noise, std: 0.5}\n"
    )
    comp = compare(load_scenario(path))
    s = comp.scenario
    for name in ("analytic", "mujoco"):
        rec = comp.recordings[name]
        assert np.abs(rec.disturbance[:, 1]).max() > 0.0  # the noise is there
        r = replay(s, make_plant(s, name=name), rec.omega_sq)
        np.testing.assert_array_equal(r.outputs, rec.outputs())


def test_cli_log_dir_that_is_a_file_is_bad_input(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run_cli("compare", str(sine_file(tmp_path)), "--log-dir", str(blocker))
    assert proc.returncode == 2 and proc.stdout == ""
    assert "--log-dir" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_study_is_the_whole_command_effects_figures_and_log(tmp_path):
    from btsmc.compare import EFFECTS, study

    scenario = load_scenario(sine_file(tmp_path, duration=0.15))
    figs, logs = tmp_path / "figs", tmp_path / "logs"
    counts: list[int] = []
    comp = study(scenario, log_dir=logs, effects=True, figures=figs, progress=counts.append)
    assert comp.status == "ok" and comp.stopped == ""
    assert counts[-1] == 2 * scenario.n_steps  # one count over both closed-loop runs
    assert list(comp.extra["effects"]) == [e.key for e in EFFECTS]
    assert set(comp.extra["rotor_limits"]) == {"analytic", "mujoco"}
    assert comp.extra["rotor_spin_closed_loop"]["status"] == "ok"
    assert len(comp.extra["figures"]) == 3 + len(EFFECTS)
    assert all(Path(f).is_file() for f in comp.extra["figures"])
    assert comp.logs == [str(p) for p in logs.glob("*.mcap")] and comp.log == comp.logs[0]


def test_a_study_stopped_in_the_comparison_says_so_and_keeps_its_log(tmp_path):
    from btsmc.compare import study

    scenario = load_scenario(sine_file(tmp_path, duration=0.15))
    comp = study(scenario, log_dir=tmp_path, effects=True, should_stop=lambda: True)
    assert comp.status == "interrupted" and comp.stopped == "comparison"
    assert "effects" not in comp.extra and comp.open_loop == {}
    assert len(comp.logs) == 1 and Path(comp.logs[0]).is_file()
