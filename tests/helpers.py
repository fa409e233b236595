"""Shared test helpers: the CLI in a subprocess, scenario YAML templates, what a closed log is,
the Foxglove layout's plot paths followed down to a logged number, and the fixtures of tests
that come in a unit and an integration half."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

import yaml
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap_ros1.decoder import DecoderFactory

from btsmc.controllers.discovery import ENTRY_POINT_GROUP
from btsmc.logread import LoggedRun, read_log
from btsmc.recorders.memory import MemoryRecorder
from btsmc.simulation import simulate
from btsmc.state import Reference, State
from btsmc.sweep import scenario_with

ROOT = Path(__file__).resolve().parent.parent  # the repository
SCENARIOS = ROOT / "scenarios"
BAD_SCENARIOS = ROOT / "tests" / "data" / "bad_scenarios"
BAD_MANIFEST = yaml.safe_load((BAD_SCENARIOS / "cases.yaml").read_text(encoding="utf-8"))
BTSMC = [sys.executable, "-m", "btsmc"]  # the CLI as a user runs it


# --- the CLI in a subprocess ---------------------------------------------------------------------


def _cli_env(pythonpath: Iterable[Path] = ()) -> dict[str, str]:
    """This process's environment without BTSMC_DEBUG; with PYTHONPATH (then ROOT) if given."""
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    if paths := list(pythonpath):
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
        env=_cli_env(pythonpath),
    )


def popen_cli(
    args: Iterable[str], cwd: Path | None = None, stdout: IO | int | None = None,
    stderr: IO | int | None = None, **kw: Any,
) -> subprocess.Popen:  # fmt: skip
    """Start `python -m btsmc ARGS` in the background (to signal or kill it mid-run)."""
    return subprocess.Popen(
        [*BTSMC, *args], cwd=cwd or ROOT, env=_cli_env(), stdout=stdout, stderr=stderr, **kw
    )


def start_long_run(tmp: Path, name: str, **kw: Any) -> tuple[subprocess.Popen, Path]:
    """Start `btsmc run --json` on a 600 s step scenario logging to tmp/logs, to be stopped
    mid-run; `kw` goes to Popen. Returns the process and the log directory."""
    scenario = write_scenario(tmp, name=name, duration=600.0, timestep=0.001)
    logs = tmp / "logs"
    return popen_cli(["run", str(scenario), "--log-dir", str(logs), "--json"], **kw), logs


def kill_if_running(proc: subprocess.Popen) -> None:
    """Kill a CLI process a test started if it still runs, and reap it (for `finally:`)."""
    if proc.poll() is None:
        proc.kill()
        proc.communicate()


def json_lines(stdout: str) -> list[dict]:
    """The `--json` objects on stdout, one per line (every line must be one)."""
    return [json.loads(line) for line in stdout.splitlines()]


# --- scenario files --------------------------------------------------------------------------------
_STEP_REFERENCES = """\
references:
  phi:   {{type: step, value: 0.18}}
  theta: {{type: step, value: 0.10}}
  psi:   {{type: step, value: 0.15}}
  z:     {{type: step, value: 0.02}}
"""
SCENARIO_TEMPLATE = (
    """\
version: 1
name: {name}
duration: {duration}
timestep: {timestep}
plant: {plant}
actuation: {actuation}
controller:
  type: {controller}
"""
    + _STEP_REFERENCES
)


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


SINE_REFERENCES = """\
references:
  phi:   {type: sine, amplitude: 1.0, omega: 0.5}
  theta: {type: sine, amplitude: 1.0, omega: 0.5, phase: 1.5707963267948966}
  psi:   {type: sine, amplitude: 1.0, omega: 1.0}
  z:     {type: ramp, slope: 0.2}
"""
"""the paper's sine tracking references as scenario YAML"""
_SINE_REFERENCES = SINE_REFERENCES.replace("{", "{{").replace("}", "}}")  # for str.format

SINE_BTSMC = (
    """\
version: 1
name: {name}
duration: {duration}
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
"""
    + _SINE_REFERENCES
    + """\
disturbances:
  - {{channel: phi, type: step, start: 0.1, magnitude: 0.1055}}
  - {{channel: z, type: step, start: 0.1, magnitude: 2.8}}
"""
)


EVERY_STEP_LOG = "log: {rate: null}\n"
"""a scenario's `log:` block that keeps every control step (the default keeps 1 kHz)"""


def every_step_log(path: Path) -> Path:
    """The scenario file at `path` (which has no `log:` block) logging every control step."""
    path.write_text(path.read_text() + EVERY_STEP_LOG)
    return path


def btsmc_scenario(tmp: Path, duration: float = 0.2, name: str = "log-btsmc") -> Path:
    """The paper's sine tracking with BTSMC on MuJoCo at 1e-4 s, disturbed from 0.1 s."""
    path = tmp / f"{name}.yaml"
    path.write_text(SINE_BTSMC.format(name=name, duration=duration))
    return path


COMPARE_SINE = (
    """\
version: 1
name: cmp-sine
duration: {duration}
timestep: 0.001
plant: analytic
actuation: {actuation}
controller:
  type: pid
"""
    + _SINE_REFERENCES
    + """\
disturbances:
  - {{channel: phi, type: step, start: 0.1, magnitude: 0.05}}
"""
)


def sine_file(tmp_path: Path, duration: float = 0.5, actuation: str = "ideal") -> Path:
    """The sine scenario `btsmc compare` is tested on (PID on the analytic plant)."""
    path = tmp_path / "cmp-sine.yaml"
    path.write_text(COMPARE_SINE.format(duration=duration, actuation=actuation))
    return path


PID_PHI_STEP = """\
version: 1
name: {name}
duration: {duration}
timestep: 0.001
plant: mujoco
controller: {{type: pid}}
references:
  phi: {{type: step, value: 0.1}}
  theta: {{type: constant, value: 0.0}}
  psi: {{type: constant, value: 0.0}}
  z: {{type: constant, value: 0.0}}
"""
"""PID holding the hover but for a roll step, on MuJoCo: format with name and duration"""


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


def topic_counts(path: Path | str) -> dict[str, int]:
    """Messages per topic, from the log's summary statistics."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {
        ch.topic: summary.statistics.channel_message_counts.get(cid, 0)
        for cid, ch in summary.channels.items()
    }


def flushed_messages(path: Path | str) -> int:
    """Messages a reader can get from the file as it is now (complete chunks only)."""
    count = 0
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                count += isinstance(record, Message)
        except Exception:
            pass
    return count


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


# --- the BTSMC law, compiled and interpreted: scenario changes through each of its branches
LAW_STEP = SCENARIOS / "paper_step.yaml"
LAW_CASES = {
    "sign_beta_half": {"duration": 0.6, "timestep": 0.0005},
    "sat_beta_0.3": {
        "duration": 0.6,
        "timestep": 0.0005,
        "controller.params.beta": 0.3,
        "controller.params.switching": "sat",
    },
    "tanh_fixed_ta": {
        "duration": 0.6,
        "timestep": 0.0005,
        "controller.params.beta": 0.4,
        "controller.params.switching": "tanh",
        "controller.params.t_a": 0.2,
        "controller.params.gravity_feedforward": True,
        # the barrier's guarded gain throws the vehicle out of the flight envelope at 0.26 s;
        # this case is about the law's branches, so the envelope is opened wide
        "limits.rate": 1e3,
        "limits.speed": 1e3,
        "limits.z_error": 1e4,
        "limits.attitude_error": 1e4,
        "limits.tilt_deg": 180.0,
    },
}


def fly_law_case(changes: dict) -> MemoryRecorder:
    """The paper's step with `changes`, flown to the end; its recorded samples."""
    rec = MemoryRecorder()
    result = simulate(scenario_with(LAW_STEP, changes), recorders=[rec])
    assert result.status == "ok", result.message
    return rec


# --- user controllers ------------------------------------------------------------------------
EXAMPLE = ROOT / "examples" / "my_controller"
PD_PATH = "my_controller:PDController"

PLUGIN_TEMPLATE = (
    """\
version: 1
name: plugin-step
duration: {duration}
timestep: 0.001
plant: mujoco
actuation: rotors
controller:
  type: {type}
{params}"""
    + _STEP_REFERENCES
)


def plugin_scenario_file(tmp: Path, type_: str, params: str = "", duration: float = 0.5) -> Path:
    """A step scenario flying controller `type_` with `params` (YAML), numbered in `tmp`."""
    block = "  params:\n" + textwrap.indent(params, "    ") if params else ""
    path = tmp / f"s{len(list(tmp.glob('s*.yaml')))}.yaml"
    path.write_text(
        PLUGIN_TEMPLATE.format(type=type_, params=block, duration=duration), encoding="utf-8"
    )
    return path


def install_entry_point(site: Path, name: str = "pd", value: str = PD_PATH) -> Path:
    """A distribution declaring `name = value` in group btsmc.controllers, under `site`."""
    dist = site / "btsmc_example_plugins-0.1.dist-info"
    dist.mkdir(parents=True, exist_ok=True)
    (dist / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: btsmc-example-plugins\nVersion: 0.1\n", encoding="utf-8"
    )
    (dist / "entry_points.txt").write_text(
        f"[{ENTRY_POINT_GROUP}]\n{name} = {value}\n", encoding="utf-8"
    )
    return site


AGREEMENT_SINE = (
    """\
version: 1
name: agreement-sine
duration: 2.0
timestep: 0.001
plant: mujoco
actuation: ideal
controller:
  type: pid
"""
    + SINE_REFERENCES
)
"""the paper's sine tracking, PID on MuJoCo with ideal actuation, for the plants' agreement"""


# --- the controller contract ----------------------------------------------------------------
CONTRACT_DT = 1e-3  # s, the control period the controller contract is checked at


def contract_state(t: float, phi: float) -> State:
    """A state off the hover in every channel, scaled by `phi` (rad), for the contract checks."""
    return State(
        t, phi, -0.5 * phi, 0.2 * phi, 0.1, -0.1, 0.05, 0.3 * phi, 0.0,
        (0.0, 0.0, 0.3 * phi), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0),
        (40.0, 40.0, 40.0, 40.0),
    )  # fmt: skip


CONTRACT_REF = Reference((0.1, 0.05, 0.02, 0.5), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0))
