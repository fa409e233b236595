"""Reading a run back from its MCAP log as full arrays: the inverse of the writer (writer.py).

`read_log(path)` gives a `LoggedRun`: the `btsmc.run` and `btsmc.summary` metadata, the RunInfo
rebuilt from them, every topic decoded into a numpy structured array (one row per message, the
fields named by their dotted paths, e.g. 'phi.reference'), and `data`, a MemoryRecorder filled
from the log (t, ref, ref_rate, x, x_rate, u_cmd, u_real, omega, saturated, disturbance,
position, quat_xyzw, diagnostics, diagnostic_names), which figures and reports take as they take
a live recording. Position and attitude are logged at the 3-D rate (<= 60 Hz) and are held
between their samples. The numeric topics are fixed-size ROS 1 messages, decoded here in one
`numpy.frombuffer` per topic from the schema text stored in the log itself.

Memory grows with the log (every message is held); stream.py reads the same run in one pass in
bounded memory, for `btsmc report`.

A file holding several runs (btsmc compare) is read one run at a time by its topic prefix.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader

from btsmc import CHANNELS
from btsmc.errors import BtsmcError
from btsmc.recorders.base import RunInfo, RunSummary
from btsmc.recorders.mcap.metadata import RUN_METADATA, SUMMARY_METADATA, run_info, run_summary
from btsmc.recorders.mcap.ros1 import parse_definition
from btsmc.recorders.mcap.topics import diagnostics_message
from btsmc.recorders.memory import MemoryRecorder

_NUMPY = {"d": "<f8", "f": "<f4", "?": "?", "b": "i1", "B": "u1", "h": "<i2", "H": "<u2",
          "i": "<i4", "I": "<u4", "q": "<i8", "Q": "<u8"}  # fmt: skip


class LogError(BtsmcError, ValueError):
    """The file is not a btsmc log, or not the run asked for."""

    exit_code = 2


@dataclass
class RunHeader:
    """What the metadata records say about one run of a log."""

    path: Path
    prefix: str
    run: dict[str, str]
    """the `btsmc.run` metadata record"""
    summary: dict[str, str] | None
    """the `btsmc.summary` record, None when the run never closed (a recovered file)"""
    info: RunInfo

    @property
    def summary_metrics(self) -> dict[str, dict[str, Any]] | None:
        return json.loads(self.summary["metrics"]) if self.summary else None

    @property
    def run_summary(self) -> RunSummary | None:
        return run_summary(self.summary)


@dataclass
class LoggedRun(RunHeader):
    """One run read from a log, every message held."""

    topics: dict[str, np.ndarray] = field(default_factory=dict)
    """'tracking', 'diagnostics', 'body', ...: structured arrays, one row per message"""
    log_times: dict[str, np.ndarray] = field(default_factory=dict)
    """the same topics' log times [ns]"""
    counts: dict[str, int] = field(default_factory=dict)
    """messages per full topic name, including /tf and /quad/scene"""
    data: MemoryRecorder = field(default_factory=MemoryRecorder)


def run_prefixes(path: Path | str) -> list[str]:
    """The topic prefixes of the runs in a log ('' for a single run), in the order written."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [m.metadata.get("prefix", "") for m in _metadata(reader, RUN_METADATA)]


def read_logs(path: Path | str) -> list[LoggedRun]:
    """Every run in the log."""
    return [read_log(path, prefix) for prefix in run_prefixes(path)]


def run_records(
    reader: Any, path: Path, prefix: str | None
) -> tuple[str, dict[str, str], dict[str, str] | None]:
    """(prefix, `btsmc.run` record, `btsmc.summary` record or None) of the run under `prefix`
    ('' for a single-run log; None: the file's only run)."""
    runs = {m.metadata.get("prefix", ""): m.metadata for m in _metadata(reader, RUN_METADATA)}
    if not runs:
        raise LogError(f"{path}: no '{RUN_METADATA}' metadata record (not a btsmc log?)")
    if prefix is None:
        if len(runs) > 1:
            raise LogError(f"{path}: holds {len(runs)} runs {sorted(runs)}; name a prefix")
        prefix = next(iter(runs))
    if prefix not in runs:
        raise LogError(f"{path}: no run with topic prefix {prefix!r} (has {sorted(runs)})")
    summaries = {
        m.metadata.get("prefix", ""): m.metadata for m in _metadata(reader, SUMMARY_METADATA)
    }
    summary = summaries.get(prefix)
    return prefix, dict(runs[prefix]), None if summary is None else dict(summary)


def read_log(path: Path | str, prefix: str | None = None) -> LoggedRun:
    """The run under `prefix` ('' for a single-run log; None: the file's only run)."""
    path = Path(path)
    with open(path, "rb") as f:
        reader = make_reader(f)
        prefix, run, summary = run_records(reader, path, prefix)
        base = f"{prefix}/quad/"
        datas: dict[str, list[bytes]] = {}
        times: dict[str, list[int]] = {}
        schemas: dict[str, tuple[str, str]] = {}
        counts: dict[str, int] = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            topic = channel.topic
            if not (topic.startswith(base) or topic == f"{prefix}/tf"):
                continue
            counts[topic] = counts.get(topic, 0) + 1
            if channel.message_encoding != "ros1" or schema is None:
                continue
            name = topic.removeprefix(base)
            if name not in datas:
                datas[name], times[name] = [], []
                schemas[name] = (schema.name, schema.data.decode())
            datas[name].append(message.data)
            times[name].append(message.log_time)
    topics: dict[str, np.ndarray] = {}
    log_times: dict[str, np.ndarray] = {}
    for name, chunks in datas.items():
        order = np.argsort(np.asarray(times[name], dtype=np.int64), kind="stable")
        arr = decode(message_dtype(schemas[name][1]), chunks)
        topics[name] = arr[order]
        log_times[name] = np.asarray(times[name], dtype=np.int64)[order]
    info = run_info(run, len(topics.get("tracking", ())))
    out = LoggedRun(path, prefix, run, summary, info, topics, log_times, counts)
    out.data = _memory(out)
    return out


def _metadata(reader: Any, name: str) -> list[Any]:
    try:
        return [m for m in reader.iter_metadata() if m.name == name]
    except Exception:  # a file without a summary section: scan it
        return []


def message_dtype(definition: str) -> np.dtype:
    """The numpy dtype of a fixed-size ROS 1 message, its fields named by their dotted paths."""
    fmt, paths = parse_definition(definition)
    codes = fmt.removeprefix("<")
    return np.dtype([(p, _NUMPY[c]) for p, c in zip(paths, codes, strict=True)])


def decode(dtype: np.dtype, chunks: list[bytes]) -> np.ndarray:
    """The messages `chunks` (each one message's bytes) as one structured array."""
    blob = b"".join(chunks)
    if len(blob) != dtype.itemsize * len(chunks):
        raise LogError("messages of a topic differ in size (not a fixed-size btsmc message)")
    return np.frombuffer(blob, dtype=dtype)


def times_of(log_times_ns: np.ndarray, timestep_s: float) -> np.ndarray:
    """t [s] of each sample exactly as the loop computed it: n * timestep, n the physics step."""
    steps = np.rint(log_times_ns / (timestep_s * 1e9)).astype(np.int64)
    return steps * timestep_s


def sample_times(run: LoggedRun) -> np.ndarray:
    """t [s] of each sample exactly as the loop computed it: n * timestep, n the physics step."""
    return times_of(run.log_times.get("tracking", np.zeros(0, dtype=np.int64)), run.info.timestep_s)


def columns(arr: np.ndarray | None, names: list[str], n: int) -> np.ndarray:
    """The fields `names` of a structured array as an (n, len(names)) float array."""
    if arr is None or n == 0:
        return np.zeros((n, len(names)))
    return np.column_stack([np.asarray(arr[name], dtype=float) for name in names])


REF = [f"{c}.reference" for c in CHANNELS]
REF_RATE = [f"{c}.reference_rate" for c in CHANNELS]
STATE = [f"{c}.state" for c in CHANNELS]
RATE = [f"{c}.rate" for c in CHANNELS]
U_CMD = [f"u_cmd.u{i}" for i in range(1, 5)]
U_REAL = [f"u_real.u{i}" for i in range(1, 5)]
OMEGA = [f"rotor_speed.w{i}" for i in range(1, 5)]
DISTURBANCE = [f"disturbance.{k}" for k in ("tau_x", "tau_y", "tau_z", "force_z")]
"""the tracking message's fields behind each MemoryRecorder array"""


def _memory(run: LoggedRun) -> MemoryRecorder:
    rec = MemoryRecorder()
    info = run.info
    rec.info = info
    rec.summary = run.run_summary
    rec.diagnostic_names = info.diagnostic_names
    tr = run.topics.get("tracking")  # the inputs ride in the tracking message too
    n = 0 if tr is None else len(tr)
    rec.n = n
    rec.t = sample_times(run)
    rec.ref = columns(tr, REF, n)
    rec.ref_rate = columns(tr, REF_RATE, n)
    rec.x = columns(tr, STATE, n)
    rec.x_rate = columns(tr, RATE, n)
    rec.u_cmd = columns(tr, U_CMD, n)
    rec.u_real = columns(tr, U_REAL, n)
    rec.omega = columns(tr, OMEGA, n)
    rec.saturated = np.asarray(tr["saturated"], dtype=bool) if tr is not None else np.zeros(n, bool)
    rec.disturbance = columns(tr, DISTURBANCE, n)
    body = run.topics.get("body")
    if body is not None and len(body) and n:
        held = np.searchsorted(run.log_times["body"], run.log_times["tracking"], side="right") - 1
        held = np.clip(held, 0, len(body) - 1)
        rec.position = np.column_stack([body[f"position.{k}"][held] for k in "xyz"])
        rec.quat_xyzw = np.column_stack([body[f"orientation.{k}"][held] for k in "xyzw"])
    else:
        rec.position, rec.quat_xyzw = np.zeros((n, 3)), np.zeros((n, 4))
    names = info.diagnostic_names
    rec.diagnostics = np.zeros((n, len(names)))
    diag = run.topics.get("diagnostics")
    if names and diag is not None and n:
        message, order = diagnostics_message(info.controller, names)
        m = min(n, len(diag))  # a recovered log may end between a sample's two messages
        rec.diagnostics[m:] = np.nan
        for k, path in enumerate(message.field_paths):
            rec.diagnostics[:m, order[k]] = diag[path][:m]
    return rec
