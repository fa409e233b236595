"""The numeric topics of a log: their names, their ROS 1 schemas, and the per-sample packing.

    <prefix>/quad/tracking     btsmc/Tracking    every logged step
    <prefix>/quad/diagnostics  btsmc/<Ctrl>Diagnostics  every logged step (when the controller
                               has diagnostics)
    <prefix>/quad/body         btsmc/Body        at the 3-D rate (btsmc/recorders/mcap/scene.py)
    <prefix>/quad/position     btsmc/PositionTracking  every logged step, only for a run that
                               flies a position path (references.position): the path's point,
                               the position and their difference [m] per axis, and the distance
    <prefix>/quad/estimate     btsmc/Estimate    every logged step, with sensors: the state the
                               controller saw and its error against the truth (docs/sensing.md)
    <prefix>/quad/imu          btsmc/Imu         every logged step, with sensors: the gyro and
                               accelerometer reading behind that estimate
    <prefix>/quad/wind         btsmc/Wind        every logged step, only when the run has wind:
                               the air's velocity x, y, z [m/s, world] (docs/wind.md)

The messages are fixed-size ROS 1 messages (btsmc/recorders/mcap/ros1.py says why and how).
`sample_writer` builds the closure the recorder calls at every logged step: it packs one
tracking message (and one diagnostics message) with one `struct` call each and hands them to the
SDK's two-argument log call, the cheapest it has.
"""

from __future__ import annotations

import operator
import re
import struct
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from btsmc import CHANNELS
from btsmc.recorders.base import Sample
from btsmc.recorders.mcap.ros1 import HEADER_FORMAT, Ros1Message
from btsmc.state import State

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

POSITION = Ros1Message(
    "btsmc/PositionTracking",
    (
        ("reference", _XYZ),
        ("state", _XYZ),
        ("error", _XYZ),
        ("", (("distance", _F),)),
    ),
    (("reference", "btsmc/Vector3"), ("state", "btsmc/Vector3"), ("error", "btsmc/Vector3")),
)
"""/quad/position: the position path's point and the vehicle's position [m, world]"""


def position_writer(
    log_position: Callable[[bytes, int], Any], record: Callable[[Sample], None]
) -> Callable[[Sample], None]:
    """`record` followed by one /quad/position message (a run that flies a position path), its
    Header seq counting the samples as /quad/tracking's does."""
    pack = POSITION.packer().pack
    seq = 0

    def record_with_position(sample: Sample) -> None:
        nonlocal seq
        record(sample)
        seq += 1
        r = sample.position_ref
        if r is None:
            return
        x, y, z = sample.state.position
        ex, ey, ez = x - r[0], y - r[1], z - r[2]
        ns = round(sample.t * 1e9)
        sec, nsec = divmod(ns, NS_PER_S)
        d = (ex * ex + ey * ey + ez * ez) ** 0.5
        log_position(pack(seq - 1, sec, nsec, 0, *r, x, y, z, ex, ey, ez, d), ns)

    return record_with_position


ESTIMATE = Ros1Message(
    "btsmc/Estimate",
    tuple(
        (c, tuple((name, _F) for name in ("state", "rate", "error", "error_rate")))
        for c in CHANNELS
    ),
    tuple((c, "btsmc/ChannelEstimate") for c in CHANNELS),
)
IMU = Ros1Message(
    "btsmc/Imu",
    (("gyro", _XYZ), ("accel", _XYZ)),
    (("gyro", "btsmc/Vector3"), ("accel", "btsmc/Vector3")),
)
SENSING_TOPICS = ("estimate", "imu")
"""under <prefix>/quad/ at every logged step, only with sensors"""
WIND = Ros1Message("btsmc/Wind", (("", _XYZ),))
"""the wind the drag saw over the step that follows the sample (x, y, z [m/s], world frame)"""

_STATE_CHANNEL_FIELDS = ("phi", "theta", "psi", "phi_rate", "theta_rate", "psi_rate", "z", "z_rate")
if State._fields[1:9] != _STATE_CHANNEL_FIELDS:  # record() unpacks state[1:9] in this order
    raise ImportError(f"State's fields 1..8 must be {_STATE_CHANNEL_FIELDS}")

NUMERIC_TOPICS = ("tracking", "diagnostics")
"""the topics written at every logged step, under <prefix>/quad/"""
SCENE_TOPICS = ("body", "scene")
"""under <prefix>/quad/ at the 3-D rate, with <prefix>/tf"""


def topic_name(prefix: str, name: str) -> str:
    """The full topic of `name` ('tracking', 'scene', ...) for a run under `prefix`."""
    return f"{prefix}/quad/{name}"


def run_topics(
    prefix: str,
    has_diagnostics: bool,
    has_sensing: bool = False,
    has_wind: bool = False,
    has_position: bool = False,
) -> list[str]:
    """Every topic of one run, in the order the `btsmc.run` record lists them."""
    return (
        [f"{prefix}/tf"]
        + [topic_name(prefix, t) for t in SCENE_TOPICS]
        + [topic_name(prefix, t) for t in NUMERIC_TOPICS if t != "diagnostics" or has_diagnostics]
        + ([topic_name(prefix, t) for t in SENSING_TOPICS] if has_sensing else [])
        + ([topic_name(prefix, "position")] if has_position else [])
        + ([topic_name(prefix, "wind")] if has_wind else [])
    )


def sensing_writer(
    log_estimate: Callable[[bytes, int], Any], log_imu: Callable[[bytes, int], Any]
) -> Callable[[Sample, int, int, int, int], None]:
    """What `record` calls with sensors: one /quad/estimate and one /quad/imu message of the
    sample's estimate and IMU reading, `(sample, seq, sec, nsec, ns)`."""
    pack_estimate = ESTIMATE.packer().pack
    pack_imu = IMU.packer().pack

    def write(sample: Sample, seq: int, sec: int, nsec: int, ns: int) -> None:
        est, st = sample.estimate, sample.state
        if est is None or sample.imu is None:
            return
        phi, theta, psi, dphi, dtheta, dpsi, z, dz = est[1:9]
        tphi, ttheta, tpsi, tdphi, tdtheta, tdpsi, tz, tdz = st[1:9]
        values = (
            phi, dphi, phi - tphi, dphi - tdphi,
            theta, dtheta, theta - ttheta, dtheta - tdtheta,
            psi, dpsi, psi - tpsi, dpsi - tdpsi,
            z, dz, z - tz, dz - tdz,
        )  # fmt: skip
        log_estimate(pack_estimate(seq, sec, nsec, 0, *values), ns)
        log_imu(pack_imu(seq, sec, nsec, 0, *sample.imu), ns)

    return write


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


class Counter(Protocol):
    """Holds how many samples a recorder has logged (the Header `seq` of the next one)."""

    samples: int


def sample_writer(
    counter: Counter,
    log_tracking: Callable[[bytes, int], Any],
    log_diag: Callable[[bytes, int], Any] | None,
    diagnostic_names: tuple[str, ...],
    controller: str,
    publish_3d: Callable[[Sample, int, int], None],
    every_3d: int,
    check_every: int,
    flush_if_due: Callable[[], None],
    pace: Callable[[float], None] | None,
    write_sensing: Callable[[Sample, int, int, int, int], None] | None = None,
) -> Callable[[Sample], None]:
    """The recorder's `record`: one logged control step as one or two ROS 1 messages.

    `publish_3d(sample, seq, ns)` runs every `every_3d`-th sample; `flush_if_due()` and, live,
    `pace(t)` every `check_every`-th; `counter.samples` counts the samples logged.
    """
    pack_tracking = TRACKING.packer().pack
    pack_header = struct.Struct("<" + HEADER_FORMAT).pack
    pack_diag = reorder = None
    if log_diag is not None:
        diag_msg, order = diagnostics_message(controller, diagnostic_names)
        pack_diag = diag_msg.packer().pack
        if order != tuple(range(len(diagnostic_names))):
            reorder = operator.itemgetter(*order) if len(order) > 1 else None
    raw = np.ndarray if reorder is None else None  # float64 diagnostics in wire order

    def record(sample: Sample) -> None:
        """One logged control step: one or two ROS 1 messages, and the 3-D topics at <= 60 Hz."""
        seq = counter.samples
        counter.samples = seq + 1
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
        if write_sensing is not None:
            write_sensing(sample, seq, sec, nsec, ns)
        if seq % every_3d == 0:
            publish_3d(sample, seq, ns)
        if seq % check_every == 0:
            flush_if_due()
            if pace is not None:
                pace(sample.t)

    return record


def with_wind(
    record: Callable[[Sample], None], counter: Counter, log_wind: Callable[[bytes, int], Any]
) -> Callable[[Sample], None]:
    """`record` that also logs the sample's wind (Sample.disturbance.wind) on /quad/wind, with
    the same Header as its tracking message; a run without wind keeps `record` itself."""
    pack_wind = WIND.packer().pack

    def record_with_wind(sample: Sample) -> None:
        record(sample)
        seq = counter.samples - 1
        ns = round(sample.t * 1e9)
        sec, nsec = divmod(ns, NS_PER_S)
        log_wind(pack_wind(seq, sec, nsec, 0, *sample.disturbance.wind), ns)

    return record_with_wind
