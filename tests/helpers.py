"""Shared test helpers: the CLI in a subprocess, scenario YAML templates, what a closed log is,
and the Foxglove layout's plot paths followed down to a logged number."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory

from btsmc.logread import LoggedRun, read_log

ROOT = Path(__file__).resolve().parent.parent
"""the repository: scenarios/, examples/, foxglove/ and tests/data/ are read from here"""
SCENARIOS = ROOT / "scenarios"
DATA = ROOT / "tests" / "data"
BTSMC = [sys.executable, "-m", "btsmc"]
"""the CLI as a user runs it"""


# --- the CLI in a subprocess ---------------------------------------------------------------------


def cli_env(pythonpath: Iterable[Path] = ()) -> dict[str, str]:
    """This process's environment without BTSMC_DEBUG; with PYTHONPATH (then ROOT) if given."""
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    paths = list(pythonpath)
    if paths:
        env["PYTHONPATH"] = os.pathsep.join(str(p) for p in [*paths, ROOT])
    return env


def run_cli(
    *args: str, cwd: Path | None = None, timeout: float = 300, pythonpath: Iterable[Path] = ()
) -> subprocess.CompletedProcess:
    """Run `python -m btsmc ARGS` in a subprocess, as a user would."""
    return subprocess.run(
        [*BTSMC, *args],
        cwd=cwd or ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=cli_env(pythonpath),
    )


def popen_cli(
    args: Iterable[str], cwd: Path | None = None, stdout: IO | int | None = None,
    stderr: IO | int | None = None, **kw: Any,
) -> subprocess.Popen:  # fmt: skip
    """Start `python -m btsmc ARGS` in the background (to signal or kill it mid-run)."""
    return subprocess.Popen(
        [*BTSMC, *args], cwd=cwd or ROOT, env=cli_env(), stdout=stdout, stderr=stderr, **kw
    )


def json_lines(stdout: str) -> list[dict]:
    """The `--json` objects on stdout, one per line (every line must be one)."""
    return [json.loads(line) for line in stdout.splitlines()]


# --- scenario files --------------------------------------------------------------------------------

SCENARIO_TEMPLATE = """\
version: 1
name: {name}
duration: {duration}
timestep: {timestep}
plant: {plant}
actuation: {actuation}
controller:
  type: {controller}
references:
  phi:   {{type: step, value: 0.18}}
  theta: {{type: step, value: 0.10}}
  psi:   {{type: step, value: 0.15}}
  z:     {{type: step, value: 0.02}}
"""


def write_scenario(tmp: Path, **kw: object) -> Path:
    """A step scenario file (the paper's step references) with the given overrides."""
    values = dict(
        name="test-step",
        duration=3.0,
        timestep=0.001,
        plant="mujoco",
        actuation="rotors",
        controller="pid",
    )
    values.update(kw)
    path = tmp / f"{values['name']}.yaml"
    path.write_text(SCENARIO_TEMPLATE.format(**values))
    return path


SINE_BTSMC = """\
version: 1
name: {name}
duration: {duration}
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
references:
  phi:   {{type: sine, amplitude: 1.0, omega: 0.5}}
  theta: {{type: sine, amplitude: 1.0, omega: 0.5, phase: 1.5707963267948966}}
  psi:   {{type: sine, amplitude: 1.0, omega: 1.0}}
  z:     {{type: ramp, slope: 0.2}}
disturbances:
  - {{channel: phi, type: step, start: 0.1, magnitude: 0.1055}}
  - {{channel: z, type: step, start: 0.1, magnitude: 2.8}}
"""


def btsmc_scenario(tmp: Path, duration: float = 0.2, name: str = "log-btsmc") -> Path:
    """The paper's sine tracking with BTSMC on MuJoCo at 1e-4 s, disturbed from 0.1 s."""
    path = tmp / f"{name}.yaml"
    path.write_text(SINE_BTSMC.format(name=name, duration=duration))
    return path


COMPARE_SINE = """\
version: 1
name: cmp-sine
duration: {duration}
timestep: 0.001
plant: analytic
actuation: {actuation}
controller:
  type: pid
references:
  phi:   {{type: sine, amplitude: 1.0, omega: 0.5}}
  theta: {{type: sine, amplitude: 1.0, omega: 0.5, phase: 1.5707963267948966}}
  psi:   {{type: sine, amplitude: 1.0, omega: 1.0}}
  z:     {{type: ramp, slope: 0.2}}
disturbances:
  - {{channel: phi, type: step, start: 0.1, magnitude: 0.05}}
"""


def sine_file(tmp_path: Path, duration: float = 0.5, actuation: str = "ideal") -> Path:
    """The sine scenario `btsmc compare` is tested on (PID on the analytic plant)."""
    path = tmp_path / "cmp-sine.yaml"
    path.write_text(COMPARE_SINE.format(duration=duration, actuation=actuation))
    return path


# --- logs ------------------------------------------------------------------------------------------


def assert_closed_log(path: Path | str) -> LoggedRun:
    """`path` is a finished MCAP file: no .partial beside it, a summary section with statistics
    and chunk indexes that agree with the messages, and a btsmc run summary record."""
    path = Path(path)
    assert path.is_file(), f"no log at {path}"
    assert path.suffix == ".mcap"
    assert not path.with_name(path.name + ".partial").exists()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "no summary section: the file was not closed"
        assert summary.statistics is not None
        counted = sum(1 for _ in reader.iter_messages())
        assert counted == summary.statistics.message_count
        if counted:
            assert summary.chunk_indexes, "no chunk index"
    run = read_log(path)
    assert run.summary is not None, "no btsmc.summary record"
    if not counted:  # only a run a signal cut before its first step may be empty
        assert run.run_summary is not None
        assert (run.run_summary.status, run.run_summary.steps) == ("interrupted", 0)
    return run


# --- the Foxglove layout's plot paths --------------------------------------------------------------


def plot_paths(layout: dict) -> list[str]:
    """Every path plotted by the layout's Plot panels."""
    return [
        p["value"]
        for pid, cfg in layout["configById"].items()
        if pid.startswith("Plot!")
        for p in cfg["paths"]
    ]


def first_messages(log: Path | str) -> dict[str, object]:
    """Each ROS 1 topic's first message in the log, decoded by the mcap library's decoder."""
    first: dict[str, object] = {}
    decoder = DecoderFactory()
    with open(log, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.topic not in first and channel.message_encoding == "ros1":
                first[channel.topic] = decoder.decoder_for("ros1", schema)(message.data)
    return first


def resolve_plot_path(first: dict[str, object], path: str) -> object:
    """Follow a plot path (`/topic.field.field`) down the topic's first message to its value."""
    topic = max((t for t in first if path.startswith(t + ".")), key=len, default=None)
    assert topic is not None, f"{path}: no such topic in the log"
    value = first[topic]
    for part in path[len(topic) + 1 :].split("."):
        assert hasattr(value, part), f"{path}: no field {part!r}"
        value = getattr(value, part)
    return value
