"""`btsmc sweep`: sweep files, vehicle variants on both plants, determinism, outputs, bad input.

Small cases throughout (1 s at 1e-3 s, PID): the point is the machinery, not the flight.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader

from btsmc.plants import plant_from_model
from btsmc.simulation import simulate
from btsmc.sweep import build_case, load_sweep, read_table, run_sweep, scenario_with
from btsmc.variants import make_variant
from btsmc.vehicle import DEFAULT_MODEL, load_model
from tests.helpers import ROOT, run_cli

PID_STEP = ROOT / "scenarios" / "pid_step.yaml"
SMALL = """\
  duration: 1.0
  timestep: 0.001
"""


def write_sweep(tmp_path: Path, body: str, name: str = "s") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"version: 1\nname: {name}\nbase: {PID_STEP}\noverrides:\n{SMALL}{body}")
    return path


@pytest.mark.slow
def test_same_file_gives_the_same_table_whatever_the_workers(tmp_path):
    sweep = write_sweep(
        tmp_path,
        """\
grid:
  controller.params.kp: [150, 192]
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.9, high: 1.1}
  seed: {distribution: integers, low: 0, high: 1000}
samples: 3
seed: 11
""",
    )
    one = run_cli("sweep", str(sweep), "--jobs", "1", "--out", str(tmp_path / "one"))
    two = run_cli("sweep", str(sweep), "--jobs", "2", "--out", str(tmp_path / "two"))
    assert one.returncode == 0, one.stderr
    assert two.returncode == 0, two.stderr
    a = (tmp_path / "one" / "s.csv").read_bytes()
    assert a == (tmp_path / "two" / "s.csv").read_bytes()
    rows = read_table(tmp_path / "one" / "s.csv")
    assert [int(r["case"]) for r in rows] == list(range(6))
    assert [r["controller.params.kp"] for r in rows] == ["150"] * 3 + ["192"] * 3
    # common random numbers: draw j is the same at every grid point
    assert [r["vehicle.mass_scale"] for r in rows[:3]] == [
        r["vehicle.mass_scale"] for r in rows[3:]
    ]
    assert len({r["vehicle.mass_scale"] for r in rows}) == 3
    for r in rows:
        assert r["status"] == "ok"
        assert float(r["mass_kg"]) == pytest.approx(
            1.400000004 * float(r["vehicle.mass_scale"]), rel=1e-12
        )
        assert math.isfinite(float(r["rmse.z"]))
    assert (tmp_path / "one" / "s_rmse.png").stat().st_size > 10_000
    assert "6 cases (0 failed)" in one.stdout


def test_a_case_without_changes_reproduces_the_single_run(tmp_path):
    sweep = write_sweep(tmp_path, "grid:\n  plant: [mujoco, analytic]\n")
    result = run_sweep(load_sweep(sweep), jobs=1)
    for row in result.rows:
        alone = simulate(
            scenario_with(PID_STEP, {"duration": 1.0, "timestep": 0.001, "plant": row["plant"]})
        )
        for c in ("phi", "theta", "psi", "z"):
            assert row[f"rmse.{c}"] == alone.metrics["rmse"][c]
        said = yaml.safe_load(alone_text(row["plant"]))
        assert said["duration"] == 1.0 and said["plant"] == row["plant"]


def alone_text(plant: str) -> str:
    """The scenario text a changed scenario carries into its log's metadata."""
    return scenario_with(PID_STEP, {"duration": 1.0, "timestep": 0.001, "plant": plant}).text


def test_vehicle_variant_scales_the_composite_and_reaches_both_plants():
    base = make_variant(DEFAULT_MODEL, {}).vehicle
    v = make_variant(
        DEFAULT_MODEL,
        {"mass_kg": 1.7, "inertia_scale": 1.25, "inertia_z_scale": 0.9, "drag_scale": 3.0},
    )
    jx, jy, jz = v.vehicle.inertia_kgm2
    assert v.vehicle.mass_kg == pytest.approx(1.7, rel=1e-12)
    assert jx == pytest.approx(1.25 * base.inertia_kgm2[0], rel=1e-12)
    assert jy == pytest.approx(1.25 * base.inertia_kgm2[1], rel=1e-12)
    assert jz == pytest.approx(1.25 * 0.9 * base.inertia_kgm2[2], rel=1e-12)
    assert v.vehicle.translational_drag[2] == pytest.approx(3.0 * base.translational_drag[2])
    assert v.vehicle.rotational_drag[0] == pytest.approx(3.0 * base.rotational_drag[0])
    # the frame body carries the composite minus the rotor discs (models/quadrotor.xml header)
    frame = v.model.body("base_link").inertia
    share = [
        b - f
        for b, f in zip(
            base.inertia_kgm2, load_model(DEFAULT_MODEL).body("base_link").inertia, strict=True
        )
    ]
    assert frame[0] == pytest.approx(jx - share[0], rel=1e-12)
    # both plants fly the same values
    mujoco_plant = plant_from_model("mujoco", DEFAULT_MODEL, 1e-3, "rotors", model=v.model)
    analytic = plant_from_model("analytic", DEFAULT_MODEL, 1e-3, "rotors", model=v.model)
    assert (
        mujoco_plant.vehicle.inertia_kgm2 == analytic.vehicle.inertia_kgm2 == v.vehicle.inertia_kgm2
    )
    assert mujoco_plant.vehicle.mass_kg == analytic.vehicle.mass_kg == v.vehicle.mass_kg


def test_absolute_inertia_sets_the_composite_exactly():
    v = make_variant(DEFAULT_MODEL, {"inertia_x_kgm2": 0.03, "inertia_y_kgm2": 0.031})
    assert v.vehicle.inertia_kgm2[0] == pytest.approx(0.03, rel=1e-12)
    assert v.vehicle.inertia_kgm2[1] == pytest.approx(0.031, rel=1e-12)


def test_controller_model_nominal_holds_the_controller_to_the_base_vehicle(tmp_path):
    body = "grid:\n  vehicle.mass_scale: [1.3]\n"
    nominal = run_sweep(load_sweep(write_sweep(tmp_path, body, "n")), jobs=1).rows[0]
    plant = run_sweep(
        load_sweep(write_sweep(tmp_path, body + "controller_model: plant\n", "p")), jobs=1
    ).rows[0]
    # PID feeds gravity forward through g_z = cos(phi)cos(theta)/m: the nominal mass misses it
    assert nominal["rmse.z"] > 1.2 * plant["rmse.z"]


def test_disturbance_scale_and_paths_build_the_case():
    spec = load_sweep_spec(
        {
            "overrides": {
                "disturbances": [
                    {"channel": "phi", "type": "step", "start": 0.5, "magnitude": 0.1},
                    {"channel": "z", "type": "noise", "std": 0.4},
                ]
            }
        }
    )
    data, vehicle = build_case(
        {"controller": {"type": "pid", "params": {"kp": 100}}, "duration": 1.0},
        spec,
        {"disturbance_scale": 2.0, "controller.params.kp.phi": 50, "vehicle.drag_scale": 2.0},
    )
    assert data["disturbances"][0]["magnitude"] == pytest.approx(0.2)
    assert data["disturbances"][1]["std"] == pytest.approx(0.8)
    assert data["controller"]["params"]["kp"] == {"phi": 50, "theta": 100, "psi": 100, "z": 100}
    assert vehicle == {"drag_scale": 2.0}


def load_sweep_spec(extra: dict):  # type: ignore[no-untyped-def]
    from btsmc.sweep import SweepSpec

    return SweepSpec.model_validate({"version": 1, "name": "x", "base": "b.yaml", **extra})


@pytest.mark.slow
def test_json_lines_and_per_case_mcap(tmp_path):
    sweep = write_sweep(tmp_path, "grid:\n  seed: [1, 2]\n")
    out = run_cli(
        "sweep", str(sweep), "--jobs", "2", "--mcap", "--json", "--out", str(tmp_path / "o")
    )
    assert out.returncode == 0, out.stderr
    lines = [json.loads(x) for x in out.stdout.splitlines()]
    assert len(lines) == 3
    cases = sorted(lines[:2], key=lambda o: o["case"])
    assert [c["params"]["seed"] for c in cases] == [1, 2]
    assert all(c["status"] == "ok" and c["steps"] == 1000 for c in cases)
    assert lines[2]["sweep"] == "s" and lines[2]["cases"] == 2 and lines[2]["steps"] == 2000
    for c in cases:
        path = Path(c["log"])
        assert path.parent == tmp_path / "o" / "mcap"
        with path.open("rb") as f:
            reader = make_reader(f)
            topics = {ch.topic for ch in reader.get_summary().channels.values()}
            assert "/quad/tracking" in topics
            n = sum(1 for _ in reader.iter_messages(topics=["/quad/tracking"]))
            run = next(m for m in reader.iter_metadata() if m.name == "btsmc.run")
        assert n == 1000
        # the log describes the case that ran (its duration, seed and name), not the base file
        text = yaml.safe_load(run.metadata["scenario_text"])
        assert text["duration"] == 1.0 and text["timestep"] == 0.001
        assert text["seed"] == c["params"]["seed"] and text["name"] == f"s-{c['case']:05d}"


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("grid:\n  vehicle.inertia_z_scale: [3.0]\n", "grid.vehicle.inertia_z_scale: case 0"),
        ("grid:\n  vehicle.wingspan: [1.0]\n", "unknown vehicle parameter 'wingspan'"),
        ("grid:\n  controller.params.gain: [1.0]\n", "has a parameter 'gain'"),
        ("grid:\n  controller.params.kp: [-5]\n", "grid.controller.params.kp: case 0"),
        ("random:\n  seed: {distribution: gauss, mean: 1}\n", "unknown distribution 'gauss'"),
        ("random:\n  seed: {distribution: uniform, low: 2, high: 1}\n", "must be greater than low"),
        ("grid:\n  disturbances[3].magnitude: [1.0]\n", "case 0"),
        ("gird:\n  seed: [1]\n", "unknown key 'gird'"),
        ("grid:\n  seed: []\n", "grid.seed"),
    ],
)
def test_bad_sweep_files_get_one_line_and_exit_2(tmp_path, body, expected):
    sweep = write_sweep(tmp_path, body)
    out = run_cli("sweep", str(sweep), "--dry-run")
    assert out.returncode == 2, out.stdout + out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{sweep}:"), lines[0]
    assert expected in lines[0], lines[0]
    assert not (tmp_path / "s").exists()


def test_the_bundled_example_validates():
    out = run_cli(
        "sweep", str(ROOT / "scenarios" / "sweeps" / "paper_step_mass.yaml"), "--dry-run", "--json"
    )
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.splitlines()[-1])
    assert summary["cases"] == 200


def test_sigterm_keeps_the_finished_cases_and_exits_143(tmp_path):
    import os
    import signal
    import subprocess
    import sys

    sweep = write_sweep(
        tmp_path, "random:\n  seed: {distribution: integers, low: 0, high: 9}\nsamples: 60\n"
    )
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "btsmc",
            "sweep",
            str(sweep),
            "--engine",
            "pool",
            "--jobs",
            "2",
            "--json",
            "--out",
            str(tmp_path / "o"),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"},
    )
    first = json.loads(proc.stdout.readline())  # a case has finished
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=120)  # then read on through the same buffered pipe (not communicate)
    rest, err = proc.stdout.read(), proc.stderr.read()
    assert proc.returncode == 143, err
    assert "SIGTERM" in err
    done = [first] + [json.loads(x) for x in rest.splitlines()]
    rows = read_table(tmp_path / "o" / "s.csv")
    assert 1 <= len(rows) < 60
    assert sorted(int(r["case"]) for r in rows) == sorted(c["case"] for c in done if "case" in c)


def test_a_mass_sweep_draws_rmse_against_mass(tmp_path):
    """Next to the box plots, each channel's RMSE against the swept mass, one colour per
    controller, in a file named after the parameter (the seed gets none)."""
    import matplotlib.pyplot as plt

    from btsmc.sweep import plot_rmse_against
    from btsmc.sweep.table import rmse_against_figure

    body = "grid:\n  vehicle.mass_scale: [0.9, 1.0, 1.1]\n  seed: [1, 2]\n"
    sweep = load_sweep(write_sweep(tmp_path, body, name="m"))
    result = run_sweep(sweep, jobs=1)
    paths = plot_rmse_against(result, sweep.keys, tmp_path)
    assert paths == [tmp_path / "m_rmse_vs_vehicle.mass_scale.png"] and paths[0].stat().st_size
    fig = rmse_against_figure(result, "vehicle.mass_scale")
    (line,) = fig.axes[0].get_lines()  # one controller: one colour
    assert line.get_label() == "pid" and sorted(set(line.get_xdata())) == [0.9, 1.0, 1.1]
    assert list(line.get_ydata()) == [
        r["rmse.phi"]
        for r in sorted(result.rows, key=lambda r: (r["vehicle.mass_scale"], r["rmse.phi"]))
    ]
    plt.close(fig)
