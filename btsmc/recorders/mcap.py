"""The MCAP recorder: every run as one file that replays in Foxglove / Lichtblick with no set-up.

Writing goes through the Foxglove SDK (`foxglove.open_mcap`, chunked, indexed) on a private
`foxglove.Context`, so runs in one process never mix. Chunks are not compressed by default
(`log.compression: none`): compressing in the loop's thread cost about 6 us per logged step of
a 1e-4 s run, over 10 % of the step, and logging on must stay >= 0.8 of logging off (issue 7,
benchmarks/bench_step.py). `lz4` makes the file about 30 % smaller (paper_step, 1 s: 8.4 MB
uncompressed, 5.1 MB lz4, 4.5 MB zstd), `zstd` about 45 %. Topics of a run (with `topic_prefix`
''):

    /tf                  foxglove.FrameTransforms  world->base_link, base_link->rotor1..4 (the
                         rotors are bodies spinning at w_i), world->reference (the ghost pose:
                         the reference attitude at (x, y, z_ref))                  <= 60 Hz
    /quad/body           btsmc/Body     position, velocity [world, m, m/s], orientation
                         (x, y, z, w), body_rates (p, q, r) [rad/s]                <= 60 Hz
    /quad/scene          foxglove.SceneUpdate  the vehicle (hub, arms, nose, rotor discs with
                         a blade each in the spinning rotor frames) and its translucent ghost in
                         the `reference` frame; frame-locked, lifetime forever       every 1 s
    /quad/tracking       btsmc/Tracking the control loop at each logged step: per channel
                         (phi, theta, psi, z) reference, reference_rate, state, rate, error =
                         state - reference (Eq. 17), error_rate; u_cmd.u1..u4 (the
                         controller's), u_real.u1..u4 (what the rotors produce, Eq. 10),
                         rotor_speed.w1..w4 [rad/s], saturation.w1..w4 [rad^2/s^2 clamped
                         away], saturated (any rotor); disturbance.tau_x, tau_y, tau_z [N m,
                         body], force_z [N, world]. One message, not one per concern: each
                         SDK log call costs about 1.5 us, the budget is about 12 us a sample
                                                                            every logged step
    /quad/diagnostics    btsmc/<Ctrl>Diagnostics  the controller's diagnostics: a name
                         'phi.surface' becomes the field `phi.surface` (plot path
                         /quad/diagnostics.phi.surface); absent when the controller has none
                                                                            every logged step

The numeric topics are fixed-size ROS 1 messages (btsmc/recorders/ros1.py says why and how);
their Header stamp equals the log time. Every time is simulation time in ns,
round(t * 1e9), with log time = publish time = the in-message stamp. Quaternions are x, y, z, w.

Metadata records: `btsmc.run` at the start (scenario text, resolved controller and vehicle
parameters, versions of btsmc, MuJoCo, Python and the SDK, the git commit when known, the
wall-clock start, the seed, the run's timing and the diagnostic names) and `btsmc.summary` at
the end (status, exit code, steps, wall time, metrics as JSON). Both carry `prefix`.

Crash safety: the file is written as `<name>.mcap.partial`, the current chunk is flushed to
disk at least every `flush_interval_s` of wall time (default 0.5 s), and `close` renames the
finished, indexed file to `<name>.mcap`. After a kill -9, `btsmc recover` (recorders/recover.py)
rebuilds an indexed file from the flushed chunks.

Several runs in one file (for `btsmc compare`): open one `McapLog` and take a recorder per run,
each with its own topic prefix; frames are prefixed too ('analytic/base_link'):

    with McapLog(Path("logs/compare.mcap")) as log:
        simulate(scenario_a, [log.recorder("/mujoco")])
        simulate(scenario_b, [log.recorder("/analytic")])
    # log.path is the finished file; btsmc.logread.read_log(path, prefix="/analytic") reads one

`McapRecorder(path)` alone is the one-run case: it opens its own `McapLog` and closes it.

Live (`btsmc run --live`): `McapLog(path, live=True)` also serves the same channels over the
SDK's WebSocket server on 127.0.0.1:8765 while the run goes, paced to real time (the recorder
sleeps whenever simulated time runs ahead of the wall clock); open Foxglove's "Foxglove
WebSocket" connection to ws://localhost:8765. `McapLog(None, live=True)` serves without a file.
"""

from __future__ import annotations

import functools
import json
import math
import operator
import os
import platform
import re
import struct
import subprocess
import time
from datetime import UTC, datetime
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.mcap import MCAPCompression, MCAPWriteOptions
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    Duration,
    FrameTransform,
    FrameTransforms,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector3,
)

import foxglove
from btsmc import CHANNELS, __version__
from btsmc.recorders.base import RunInfo, RunSummary, Sample
from btsmc.recorders.ros1 import HEADER_FORMAT, Ros1Message
from btsmc.rotations import quat_from_euler
from btsmc.state import State
from btsmc.vehicle import PROJECT_ROOT

RUN_METADATA = "btsmc.run"
SUMMARY_METADATA = "btsmc.summary"
SCENE_RATE_HZ = 60.0
"""the 3-D topics (/tf, /quad/scene) at no more than this rate of simulated time [Hz]"""
CHUNK_SIZE = 1 << 20
"""target uncompressed chunk size [bytes] (the SDK's default)"""
LIVE_PORT = 8765
"""the WebSocket port of `btsmc run --live` (Foxglove's default), on 127.0.0.1 only"""
FLUSH_INTERVAL_S = 0.5
"""wall time between flushes of the current chunk to disk [s] (the issue asks <= 1 s)"""
_FLUSH_CHECK_SAMPLES = 64
PARTIAL_SUFFIX = ".partial"
NS_PER_S = 1_000_000_000

_F = "float64"
_TRACK = tuple(
    (name, _F) for name in ("reference", "reference_rate", "state", "rate", "error", "error_rate")
)
_U = tuple((f"u{i}", _F) for i in range(1, 5))
_W = tuple((f"w{i}", _F) for i in range(1, 5))
_XYZ = (("x", _F), ("y", _F), ("z", _F))

_INPUT_GROUPS = (
    ("u_cmd", _U),
    ("u_real", _U),
    ("rotor_speed", _W),
    ("saturation", _W),
    ("", (("saturated", "bool"),)),
    ("disturbance", (("tau_x", _F), ("tau_y", _F), ("tau_z", _F), ("force_z", _F))),
)
TRACKING = Ros1Message(
    "btsmc/Tracking",
    (*((c, _TRACK) for c in CHANNELS), *_INPUT_GROUPS),
    (
        *((c, "btsmc/ChannelTracking") for c in CHANNELS),
        ("u_cmd", "btsmc/U"),
        ("u_real", "btsmc/U"),
        ("rotor_speed", "btsmc/Rotors"),
        ("saturation", "btsmc/Rotors"),
        ("disturbance", "btsmc/Disturbance"),
    ),
)
BODY = Ros1Message(
    "btsmc/Body",
    (
        ("position", _XYZ),
        ("velocity", _XYZ),
        ("orientation", (*_XYZ, ("w", _F))),
        ("body_rates", (("p", _F), ("q", _F), ("r", _F))),
    ),
    (
        ("position", "btsmc/Vector3"),
        ("velocity", "btsmc/Vector3"),
        ("orientation", "btsmc/Quaternion"),
        ("body_rates", "btsmc/BodyRates"),
    ),
)

_STATE_CHANNEL_FIELDS = ("phi", "theta", "psi", "phi_rate", "theta_rate", "psi_rate", "z", "z_rate")
if State._fields[1:9] != _STATE_CHANNEL_FIELDS:  # record() unpacks state[1:9] in this order
    raise ImportError(f"State's fields 1..8 must be {_STATE_CHANNEL_FIELDS}")

NUMERIC_TOPICS = ("tracking", "diagnostics")
"""the topics written at every logged step, under <prefix>/quad/"""
SCENE_TOPICS = ("body", "scene")
"""under <prefix>/quad/ at the 3-D rate, with <prefix>/tf"""
SCENE_PERIOD_S = 1.0
"""/quad/scene (static geometry, frame-locked, lifetime forever) every this much sim time [s]"""

# drawing the vehicle (plus layout, SPEC.md B§1.2; sizes from models/quadrotor.xml)
_HUB_HEIGHT_M = 0.02
_ROTOR_RADIUS_M = 0.1
_ROTOR_SPIN = (-1.0, 1.0, -1.0, 1.0)
"""spin about body z seen from above: rotors 1, 3 clockwise, 2, 4 counter-clockwise (B§1.2)"""


def log_file_name(scenario: Any, when: datetime | None = None) -> str:
    """`<scenario>_<controller>_<plant>[_ideal]_<UTC yyyymmddThhmmss>.mcap`; a character of the
    controller's name other than a letter, a digit, '_', '.' or '-' becomes '-'.

    Two runs in the same second get '-1', '-2', ... from `reserve_path`, so none overwrites
    another.
    """
    stamp = (when or datetime.now(UTC)).strftime("%Y%m%dT%H%M%S")
    actuation = "_ideal" if getattr(scenario, "actuation", "rotors") == "ideal" else ""
    controller = re.sub(r"[^A-Za-z0-9_.-]", "-", scenario.controller)  # `pkg.mod:Class` too
    return f"{scenario.name}_{controller}_{scenario.plant}{actuation}_{stamp}.mcap"


def partial_path(path: Path) -> Path:
    """Where the file is written until it is closed: `<name>.mcap.partial`."""
    return path.with_name(path.name + PARTIAL_SUFFIX)


def reserve_path(path: Path) -> Path:
    """The first of `path`, `<stem>-1.mcap`, ... whose .mcap and .partial are both free.

    The .partial is created here with O_EXCL, so parallel runs never take the same name.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    stem = path.name.removesuffix(".mcap")
    for k in range(100_000):
        candidate = path.with_name(f"{stem}.mcap" if k == 0 else f"{stem}-{k}.mcap")
        if candidate.exists():
            continue
        try:
            fd = os.open(partial_path(candidate), os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            continue
        os.close(fd)
        return candidate
    raise FileExistsError(f"no free log name for {path}")


@functools.cache
def git_commit() -> str:
    """The project's git commit (HEAD), or '' when it is not a checkout; local edits not noted."""
    try:
        out = subprocess.run(
            ["git", "-C", str(PROJECT_ROOT), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.stdout.strip() if out.returncode == 0 else ""


@functools.cache
def _version(dist: str) -> str:
    try:
        return importlib_metadata.version(dist)
    except importlib_metadata.PackageNotFoundError:
        return ""


def _json(value: Any) -> str:
    return json.dumps(value, default=str, allow_nan=True)


def diagnostics_message(
    controller: str, names: tuple[str, ...]
) -> tuple[Ros1Message, tuple[int, ...]]:
    """The diagnostics message for `names`, and the order in which to pack the values.

    'phi.s' becomes field `s` of the sub-message `phi`; a name without a dot stays at the top;
    characters a ROS 1 field cannot hold become '_'. Fields are grouped by their first part
    in order of first appearance; the returned permutation puts the values in that order.
    """
    groups: dict[str, list[tuple[int, str]]] = {}
    for index, name in enumerate(names):
        head, _, rest = name.partition(".")
        group, field = (head, rest) if rest else ("", head)
        groups.setdefault(_identifier(group) if group else "", []).append(
            (index, _identifier(field))
        )
    order: list[int] = []
    spec = []
    for group, fields in groups.items():
        seen: set[str] = set()
        out = []
        for index, field in fields:
            while field in seen:
                field += "_"
            seen.add(field)
            out.append((field, _F))
            order.append(index)
        spec.append((group, tuple(out)))
    type_name = f"btsmc/{_identifier(controller).capitalize()}Diagnostics"
    return Ros1Message(type_name, tuple(spec)), tuple(order)


def _identifier(text: str) -> str:
    out = re.sub(r"[^A-Za-z0-9_]", "_", text)
    return out if out and out[0].isalpha() else f"f_{out}"


class McapLog:
    """One MCAP file (Foxglove SDK writer), holding one run or several under topic prefixes.

    Opened on the first recorder's start (so a run that never starts leaves no file);
    `close()` finishes the summary and index and renames `<name>.mcap.partial` to `path`.
    """

    def __init__(
        self,
        path: Path | str | None,
        *,
        flush_interval_s: float = FLUSH_INTERVAL_S,
        compression: str | None = None,
        live: bool = False,
        live_port: int = LIVE_PORT,
        chunk_size: int = CHUNK_SIZE,
    ) -> None:
        self.requested = Path(path) if path is not None else None
        self.path: Path | None = self.requested
        self.flush_interval_s = flush_interval_s
        self.compression = compression
        self.live = live
        self.live_port = live_port
        self.chunk_size = chunk_size
        self.context: foxglove.Context | None = None
        self.writer: Any = None
        self.server: Any = None
        self.opened = False
        self.closed = False
        self._last_flush = 0.0

    @property
    def finished_path(self) -> Path | None:
        """The closed, indexed file; None before close or when only serving live."""
        return self.path if self.closed and self.opened and self.requested is not None else None

    def open(self) -> None:
        """Create the file (and, live, the WebSocket server on loopback) on first use."""
        if self.opened:
            return
        if self.closed:
            raise RuntimeError(f"{self.path} is already closed")
        self.opened = True
        self.context = foxglove.Context()
        if self.requested is not None:
            self.path = reserve_path(self.requested)
            codec = {"zstd": MCAPCompression.Zstd, "lz4": MCAPCompression.Lz4, None: None}
            options = MCAPWriteOptions(
                compression=codec[self.compression],
                profile="",
                compression_threads=0,
                chunk_size=self.chunk_size,
            )
            self.writer = foxglove.open_mcap(
                partial_path(self.path),
                allow_overwrite=True,
                context=self.context,
                writer_options=options,
            )
        if self.live:
            self.server = foxglove.start_server(
                name="btsmc", host="127.0.0.1", port=self.live_port, context=self.context
            )
        self._last_flush = time.monotonic()

    def recorder(self, topic_prefix: str = "") -> McapRecorder:
        """A recorder for one run, writing its topics under `topic_prefix` (e.g. '/analytic')."""
        return McapRecorder(self, topic_prefix=topic_prefix)

    def write_metadata(self, name: str, values: dict[str, str]) -> None:
        self.open()
        if self.writer is not None:
            self.writer.write_metadata(name, values)

    def flush(self) -> None:
        """End the current chunk and push it to the file."""
        if self.writer is not None:
            self.writer.flush()
        self._last_flush = time.monotonic()

    def flush_if_due(self) -> None:
        if time.monotonic() - self._last_flush >= self.flush_interval_s:
            self.flush()

    def close(self) -> None:
        """Write the summary section and index, and rename the file to its final name."""
        if self.closed:
            return
        self.closed = True
        if self.server is not None:
            self.server.stop()
            self.server = None
        if self.writer is None:
            return
        self.writer.close()
        self.writer = None
        os.replace(partial_path(self.path), self.path)  # type: ignore[arg-type]

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class McapRecorder:
    """The Recorder (btsmc/recorders/base.py) that logs one run to MCAP.

    Args:
        target: the file to write (a path ending in .mcap; a free name is chosen at start if it
            is taken), or an open `McapLog` shared with other runs.
        topic_prefix: '' for a single run; e.g. '/analytic' to hold several runs in one file.
        compression: for a file this recorder opens itself (see McapLog).
    """

    def __init__(
        self,
        target: McapLog | Path | str,
        *,
        topic_prefix: str = "",
        compression: str | None = None,
    ) -> None:
        if isinstance(target, McapLog):
            self.log, self._owns_log = target, False
        else:
            self.log, self._owns_log = McapLog(target, compression=compression), True
        if topic_prefix and (not topic_prefix.startswith("/") or topic_prefix.endswith("/")):
            raise ValueError(f"topic_prefix must look like '/name', not {topic_prefix!r}")
        self.prefix = topic_prefix
        self.frame_prefix = topic_prefix[1:] + "/" if topic_prefix else ""
        self.samples = 0
        self._channels: list[Any] = []
        self._closed = False

    @property
    def path(self) -> Path | None:
        """The file (its name is settled once the run starts); None when only serving live."""
        return self.log.path

    def topic(self, name: str) -> str:
        return f"{self.prefix}/quad/{name}"

    def frame(self, name: str) -> str:
        return name if name == "world" else self.frame_prefix + name

    # --- Recorder interface -------------------------------------------------------------------

    def start(self, info: RunInfo) -> None:
        log = self.log
        log.open()
        self.info = info
        self.wall_start = datetime.now(UTC)
        log.write_metadata(RUN_METADATA, self._run_metadata(info))
        ctx = log.context

        def numeric(topic: str, message: Ros1Message) -> Any:
            schema = foxglove.Schema(
                name=message.name, encoding="ros1msg", data=message.definition().encode()
            )
            channel = foxglove.Channel(
                self.topic(topic), schema=schema, message_encoding="ros1", context=ctx
            )
            self._channels.append(channel)
            return channel.base.log

        log_tracking = numeric("tracking", TRACKING)
        self._log_body = numeric("body", BODY)
        self._pack_body = BODY.packer().pack
        pack_tracking = TRACKING.packer().pack
        names = info.diagnostic_names
        pack_header = struct.Struct("<" + HEADER_FORMAT).pack
        log_diag = pack_diag = reorder = None
        if names:
            diag_msg, order = diagnostics_message(info.controller, names)
            log_diag = numeric("diagnostics", diag_msg)
            pack_diag = diag_msg.packer().pack
            if order != tuple(range(len(names))):
                reorder = operator.itemgetter(*order) if len(order) > 1 else None

        self._tf = FrameTransformsChannel(f"{self.prefix}/tf", context=ctx)
        self._scene = SceneUpdateChannel(self.topic("scene"), context=ctx)
        self._channels += [self._tf, self._scene]
        period = info.sample_period_s
        every_3d = max(1, math.ceil(round(1.0 / (SCENE_RATE_HZ * period), 9)))
        self._every_3d = every_3d
        self._dt_3d = every_3d * period
        self._every_scene = every_3d * max(1, round(SCENE_PERIOD_S / self._dt_3d))  # on a 3-D tick
        arm = float(info.vehicle.get("arm_length_m", 0.225))
        self._arm = arm
        self._rotor_xyz = ((0.0, -arm, _HUB_HEIGHT_M), (arm, 0.0, _HUB_HEIGHT_M),
                           (0.0, arm, _HUB_HEIGHT_M), (-arm, 0.0, _HUB_HEIGHT_M))  # fmt: skip
        self._rotor_angle = [0.0, 0.0, 0.0, 0.0]
        flush_if_due = log.flush_if_due
        pace = self._pace if log.live else None
        self._wall_zero: float | None = None
        publish_3d = self._publish_3d
        # look at the clock every 64 samples, or every 10 ms of simulated time if sooner
        check_every = max(1, min(_FLUSH_CHECK_SAMPLES, int(0.01 / period)))
        recorder = self

        raw = np.ndarray if reorder is None else None  # float64 diagnostics in wire order

        def record(sample: Sample) -> None:
            """One logged control step: one or two ROS 1 messages, and the 3-D topics at <= 60 Hz."""
            seq = recorder.samples
            recorder.samples = seq + 1
            st = sample.state
            ref = sample.ref
            r0, r1, r2, r3 = ref.value
            d0, d1, d2, d3 = ref.rate
            ns = round(sample.t * 1e9)
            sec, nsec = divmod(ns, NS_PER_S)
            # State's fields 1..8 in one unpack: phi, theta, psi, their rates, z, z_rate
            phi, theta, psi, dphi, dtheta, dpsi, z, dz = st[1:9]
            mix = sample.mix
            dist = sample.disturbance
            log_tracking(
                pack_tracking(
                    seq,
                    sec,
                    nsec,
                    0,
                    r0,
                    d0,
                    phi,
                    dphi,
                    phi - r0,
                    dphi - d0,
                    r1,
                    d1,
                    theta,
                    dtheta,
                    theta - r1,
                    dtheta - d1,
                    r2,
                    d2,
                    psi,
                    dpsi,
                    psi - r2,
                    dpsi - d2,
                    r3,
                    d3,
                    z,
                    dz,
                    z - r3,
                    dz - d3,
                    *sample.u_cmd,
                    *mix.realised_u,
                    *mix.rotor_speeds,
                    *mix.saturation,
                    True in mix.saturated,
                    *dist.torque_body,
                    dist.force_z,
                ),
                ns,  # log time; no sink id (all sinks): the two-argument call is the cheapest
            )
            if log_diag is not None:
                diag = sample.diagnostics
                if diag.__class__ is raw:  # a controller's float64 array: its bytes are the fields
                    log_diag(pack_header(seq, sec, nsec, 0) + diag.tobytes(), ns)
                else:
                    if reorder is not None:
                        diag = reorder(diag)
                    log_diag(pack_diag(seq, sec, nsec, 0, *diag), ns)  # type: ignore[misc]
            if seq % every_3d == 0:
                publish_3d(sample, seq, ns)
            if seq % check_every == 0:
                flush_if_due()
                if pace is not None:
                    pace(sample.t)

        self.record = record  # type: ignore[method-assign]
        log.flush()

    def _pace(self, t: float) -> None:
        """Live: hold the run to real time, sleeping while simulated time runs ahead."""
        now = time.monotonic()
        if self._wall_zero is None:
            self._wall_zero = now - t
        ahead = self._wall_zero + t - now
        if ahead > 0.0:
            time.sleep(ahead)

    def record(self, sample: Sample) -> None:
        """Replaced by a closure at start (fast path); see `start`."""
        raise RuntimeError("record() before start()")

    def close(self, summary: RunSummary) -> None:
        if self._closed:
            return
        self._closed = True
        log = self.log
        if log.opened:
            log.write_metadata(SUMMARY_METADATA, self._summary_metadata(summary))
        for channel in self._channels:
            channel.close()
        self._channels.clear()
        if self._owns_log:
            log.close()
        else:
            log.flush()

    # --- metadata ------------------------------------------------------------------------------

    def _run_metadata(self, info: RunInfo) -> dict[str, str]:
        return {
            "prefix": self.prefix,
            "scenario": info.scenario,
            "plant": info.plant,
            "actuation": info.actuation,
            "controller": info.controller,
            "seed": str(info.seed),
            "duration_s": repr(info.duration_s),
            "timestep_s": repr(info.timestep_s),
            "control_period_s": repr(info.control_period_s),
            "sample_period_s": repr(info.sample_period_s),
            "n_samples": str(info.n_samples),
            "diagnostic_names": _json(list(info.diagnostic_names)),
            "scenario_text": info.scenario_text,
            "scenario_path": info.scenario_path or "",
            "controller_params": _json(info.controller_params),
            "vehicle": _json(info.vehicle),
            "btsmc_version": __version__,
            "mujoco_version": _version("mujoco"),
            "python_version": platform.python_version(),
            "foxglove_sdk_version": _version("foxglove-sdk"),
            "git_commit": git_commit(),
            "wall_clock_start": self.wall_start.isoformat(),
            "frame_prefix": self.frame_prefix,
            "topics": _json(
                [f"{self.prefix}/tf"]
                + [self.topic(t) for t in SCENE_TOPICS]
                + [
                    self.topic(t)
                    for t in NUMERIC_TOPICS
                    if t != "diagnostics" or info.diagnostic_names
                ]
            ),
        }

    def _summary_metadata(self, summary: RunSummary) -> dict[str, str]:
        return {
            "prefix": self.prefix,
            "status": summary.status,
            "exit_code": str(summary.exit_code),
            "steps": str(summary.steps),
            "samples_logged": str(self.samples),
            "wall_s": repr(summary.wall_s),
            "message": summary.message,
            "metrics": _json(summary.metrics),
            "wall_clock_end": datetime.now(UTC).isoformat(),
        }

    # --- the 3-D view --------------------------------------------------------------------------

    def _publish_3d(self, sample: Sample, seq: int, ns: int) -> None:
        """/tf and /quad/body at <= 60 Hz of simulated time; /quad/scene at SCENE_PERIOD_S."""
        st = sample.state
        sec, nsec = divmod(ns, NS_PER_S)
        self._log_body(
            self._pack_body(
                seq, sec, nsec, 0, *st.position, *st.velocity, *st.quat_xyzw, *st.body_rates
            ),
            ns,
            None,
        )
        stamp = Timestamp(sec, nsec)
        speeds = sample.mix.rotor_speeds
        angles = self._rotor_angle
        base = self.frame("base_link")
        transforms = [
            FrameTransform(
                timestamp=stamp,
                parent_frame_id="world",
                child_frame_id=base,
                translation=Vector3(x=st.position[0], y=st.position[1], z=st.position[2]),
                rotation=Quaternion(
                    x=st.quat_xyzw[0], y=st.quat_xyzw[1], z=st.quat_xyzw[2], w=st.quat_xyzw[3]
                ),
            )
        ]
        for i in range(4):
            angles[i] = math.remainder(
                angles[i] + _ROTOR_SPIN[i] * speeds[i] * self._dt_3d, math.tau
            )
            x, y, z = self._rotor_xyz[i]
            transforms.append(
                FrameTransform(
                    timestamp=stamp,
                    parent_frame_id=base,
                    child_frame_id=self.frame(f"rotor{i + 1}"),
                    translation=Vector3(x=x, y=y, z=z),
                    rotation=Quaternion(
                        x=0.0, y=0.0, z=math.sin(0.5 * angles[i]), w=math.cos(0.5 * angles[i])
                    ),
                )
            )
        rv = sample.ref.value
        qx, qy, qz, qw = quat_from_euler(rv[0], rv[1], rv[2])
        transforms.append(
            FrameTransform(
                timestamp=stamp,
                parent_frame_id="world",
                child_frame_id=self.frame("reference"),
                translation=Vector3(x=st.position[0], y=st.position[1], z=rv[3]),
                rotation=Quaternion(x=qx, y=qy, z=qz, w=qw),
            )
        )
        self._tf.log(FrameTransforms(transforms=transforms), log_time=ns)
        if seq % self._every_scene != 0:
            return
        entities = [self._vehicle_entity(stamp, base, "vehicle", 1.0)]
        entities += [self._rotor_entity(stamp, i) for i in range(4)]
        entities.append(self._vehicle_entity(stamp, self.frame("reference"), "reference", 0.25))
        self._scene.log(SceneUpdate(entities=entities), log_time=ns)

    def _vehicle_entity(
        self, stamp: Timestamp, frame: str, ident: str, alpha: float
    ) -> SceneEntity:
        arm = self._arm
        ghost = alpha < 1.0
        body = Color(r=0.5, g=0.7, b=1.0, a=alpha) if ghost else Color(r=0.8, g=0.3, b=0.1, a=1.0)
        arms = Color(r=0.5, g=0.7, b=1.0, a=alpha) if ghost else Color(r=0.3, g=0.3, b=0.3, a=1.0)
        cubes = [
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=0.12, y=0.12, z=0.04), color=body
            ),
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=2 * arm, y=0.024, z=0.016), color=arms
            ),
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=0.024, y=2 * arm, z=0.016), color=arms
            ),
        ]
        nose = SpherePrimitive(
            pose=_pose(arm, 0.0, _HUB_HEIGHT_M),
            size=Vector3(x=0.03, y=0.03, z=0.03),
            color=Color(r=0.9, g=0.1, b=0.1, a=alpha),
        )
        discs = []
        if ghost:  # the ghost draws its rotor discs itself; the vehicle's spin in rotor frames
            discs = [
                CylinderPrimitive(
                    pose=_pose(*xyz),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=2 * _ROTOR_RADIUS_M, z=0.008),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=Color(r=0.5, g=0.7, b=1.0, a=alpha),
                )
                for xyz in self._rotor_xyz
            ]
        return SceneEntity(
            timestamp=stamp,
            frame_id=frame,
            id=ident,
            lifetime=Duration(0, 0),
            frame_locked=True,
            cubes=cubes,
            spheres=[nose],
            cylinders=discs,
        )

    def _rotor_entity(self, stamp: Timestamp, i: int) -> SceneEntity:
        color = (
            Color(r=0.1, g=0.4, b=0.9, a=0.6) if i % 2 == 0 else Color(r=0.9, g=0.2, b=0.2, a=0.6)
        )
        return SceneEntity(
            timestamp=stamp,
            frame_id=self.frame(f"rotor{i + 1}"),
            id=f"rotor{i + 1}",
            lifetime=Duration(0, 0),
            frame_locked=True,
            cylinders=[
                CylinderPrimitive(
                    pose=_pose(0.0, 0.0, 0.0),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=2 * _ROTOR_RADIUS_M, z=0.008),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=color,
                )
            ],
            cubes=[
                CubePrimitive(
                    pose=_pose(0.0, 0.0, 0.006),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=0.015, z=0.004),
                    color=Color(r=0.1, g=0.1, b=0.1, a=0.9),
                )
            ],
        )


def _pose(x: float, y: float, z: float) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
