"""Numeric health through the CLI: a non-finite or runaway state, or a MuJoCo numeric warning,
ends the run within one step with exit 3, one line naming the time and the channel, and a
closed log.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from btsmc.health import (
    MAX_RATE_RAD_S,
    MAX_SPEED_M_S,
)
from tests.helpers import assert_closed_log, json_lines, run_cli

DT = 0.001
FAULT_START_S = 0.1
"""every faulty scenario is healthy until here, then pushed past the bounds"""

TEMPLATE = """\
version: 1
name: {name}
duration: 0.5
timestep: {dt}
plant: {plant}
actuation: {actuation}
controller: {{type: pid{params}}}
references:
  phi: {{type: step, value: {phi_step}, start: 0.1}}
  theta: {{type: constant, value: 0.0}}
  psi: {{type: constant, value: 0.0}}
  z: {{type: constant, value: 0.0}}
# the flight envelope off: these runs are about the numeric health checks behind it
limits: {{tilt_deg: null, attitude_error: null, z_error: null, speed: null, rate: null}}
disturbances:
{disturbances}
"""

# name -> (plant, actuation, controller params, disturbances, the channel the line must name)
PHI_STEP = {"mujoco-absurd-command": 1.0e12}
"""the phi reference steps to this at t = 0.1 s (default 0.1 rad)"""
FAULTS = {
    "mujoco-nonfinite": (
        "mujoco",
        "rotors",
        "",
        f"  - {{channel: phi, type: step, start: {FAULT_START_S}, magnitude: 1.0e300}}",
        "qacc",  # MuJoCo finds the NaN acceleration (and would silently reset its data)
    ),
    "analytic-nonfinite": (
        "analytic",
        "rotors",
        "",
        f"  - {{channel: phi, type: step, start: {FAULT_START_S}, magnitude: 1.0e300}}",
        "phi_rate",
    ),
    "mujoco-yaw-runaway": (
        "mujoco",
        "rotors",
        "",
        f"  - {{channel: psi, type: step, start: {FAULT_START_S}, magnitude: 1.0e4}}",
        "psi_rate",
    ),
    "analytic-yaw-runaway": (
        "analytic",
        "rotors",
        "",
        f"  - {{channel: psi, type: step, start: {FAULT_START_S}, magnitude: 1.0e4}}",
        "psi_rate",
    ),
    "mujoco-fall": (
        "mujoco",
        "rotors",
        "",
        f"  - {{channel: z, type: step, start: {FAULT_START_S}, magnitude: -1.0e7}}",
        "z_rate",
    ),
    "analytic-fall": (
        "analytic",
        "rotors",
        "",
        f"  - {{channel: z, type: step, start: {FAULT_START_S}, magnitude: -1.0e7}}",
        "z_rate",
    ),
    "mujoco-absurd-command": (
        "mujoco",
        "ideal",
        "",
        f"  - {{channel: phi, type: step, start: {FAULT_START_S}, magnitude: 0.0}}",
        "ctrl",  # a command > 1e10 that MuJoCo would zero
    ),
}


@pytest.fixture(scope="module")
def failed_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[dict, str, Path]]:
    """All faulty scenarios in one `btsmc run` (a multi-run command): each run's JSON line, its
    stderr line and its log. Returns name -> (json, line, log path) and checks the exit."""
    tmp = tmp_path_factory.mktemp("health")
    files = []
    for name, (plant, actuation, params, dist, _) in FAULTS.items():
        path = tmp / f"{name}.yaml"
        path.write_text(
            TEMPLATE.format(
                name=name,
                phi_step=PHI_STEP.get(name, 0.1),
                dt=DT,
                plant=plant,
                actuation=actuation,
                params=params,
                disturbances=dist,
            )
        )
        files.append(path)
    logs = tmp / "logs"
    p = run_cli("run", *map(str, files), "--json", "--log-dir", str(logs), cwd=tmp)
    assert p.returncode == 3, p.stderr
    assert "Traceback" not in p.stderr
    objs = json_lines(p.stdout)
    lines = p.stderr.splitlines()
    assert len(objs) == len(lines) == len(FAULTS), p.stderr  # every run ran, one line each
    assert sorted(x.name for x in tmp.iterdir()) == sorted([*(f.name for f in files), "logs"])
    out = {}
    for path, obj, line in zip(files, objs, lines, strict=True):
        assert line.startswith(f"{path}: run failed: "), line
        out[obj["scenario"]] = (obj, line, Path(obj["log"]))
    return out


INSTANT = {
    "mujoco-nonfinite",
    "analytic-nonfinite",
    "mujoco-fall",
    "analytic-fall",
    "mujoco-absurd-command",
}
"""pushes that cross a bound in their first step; the yaw runaways take a few steps to cross,
and the absurd reference makes the first command after its step > 1e10 (ideal actuation
lets it through to MuJoCo)"""


def _fault_time(line: str) -> float:
    return float(re.search(r"run failed: t=([0-9.]+) s: ", line).group(1))  # type: ignore[union-attr]


@pytest.mark.parametrize("name", list(FAULTS))
def test_a_fault_ends_the_run_with_one_line_naming_time_and_channel(
    name: str, failed_runs: dict
) -> None:
    obj, line, _ = failed_runs[name]
    assert obj["status"] == "failed"
    m = re.search(r"run failed: t=([0-9.]+) s: (\w+)", line)
    assert m, line
    assert m.group(2) == FAULTS[name][4], line  # the channel
    t_fault = float(m.group(1))
    assert FAULT_START_S < t_fault < FAULT_START_S + 0.01, line
    if name in INSTANT:
        assert t_fault == pytest.approx(FAULT_START_S + DT), line
    assert obj["message"] in line
    for per_channel in obj["metrics"].values():  # metrics of the healthy part stay finite
        assert all(v is None or math.isfinite(v) for v in per_channel.values())


@pytest.mark.parametrize("name", list(FAULTS))
def test_the_failed_run_log_is_closed_and_holds_everything_up_to_the_fault(
    name: str, failed_runs: dict
) -> None:
    """Within one step: the last sample logged, one step before the fault, is still healthy;
    every control step before it is in the log."""
    obj, line, log = failed_runs[name]
    run = assert_closed_log(log)
    summary = run.run_summary
    assert summary is not None
    assert (summary.status, summary.exit_code, summary.steps) == ("failed", 3, obj["steps"])
    assert summary.message == obj["message"]
    t, x, rate = run.data.t, run.data.x, run.data.x_rate
    t_fault = _fault_time(line)
    assert len(t) == round(t_fault / DT)  # one sample per control step, t = 0 .. t_fault - dt
    assert t[0] == 0.0 and t[-1] == pytest.approx(t_fault - DT)
    assert all(math.isfinite(v) for v in (*x.ravel(), *rate.ravel()))
    assert abs(rate[:, :3]).max() < MAX_RATE_RAD_S and abs(rate[:, 3]).max() < MAX_SPEED_M_S


# --- the checks themselves, in-process ----------------------------------------------------------
