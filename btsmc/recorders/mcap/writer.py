"""Writing a log: `McapLog` (one MCAP file, one run or several) and `McapRecorder` (one run).

Writing goes through the Foxglove SDK (`foxglove.open_mcap`, chunked, indexed) on a private
`foxglove.Context`, so runs in one process never mix. Chunks are not compressed by default
(`log.compression: none`): compressing in the loop's thread cost about 6 us per logged step of
a 1e-4 s run, over 10 % of the step, and logging on must stay >= 0.8 of logging off
(benchmarks/bench_step.py). `lz4` makes the file about 30 % smaller (paper_step, 1 s: 8.4 MB
uncompressed, 5.1 MB lz4, 4.5 MB zstd), `zstd` about 45 %.

Crash safety: the file is written as `<name>.mcap.partial`, the current chunk is flushed to
disk at least every `flush_interval_s` of wall time (default 0.5 s), and `close` renames the
finished, indexed file to `<name>.mcap`. After a kill -9, `btsmc recover`
(btsmc/recorders/mcap/recover.py) rebuilds an indexed file from the flushed chunks.

Live (`btsmc run --live`): `McapLog(path, live=True)` also serves the same channels over the
SDK's WebSocket server on 127.0.0.1:8765 while the run goes, paced to real time (the recorder
sleeps whenever simulated time runs ahead of the wall clock); open Foxglove's "Foxglove
WebSocket" connection to ws://localhost:8765. `McapLog(None, live=True)` serves without a file.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, NamedTuple

from foxglove.mcap import MCAPCompression, MCAPWriteOptions

import foxglove
from btsmc.filenames import safe_name
from btsmc.recorders.base import RunInfo, RunSummary, Sample
from btsmc.recorders.mcap.metadata import (
    RUN_METADATA,
    SUMMARY_METADATA,
    run_metadata,
    summary_metadata,
)
from btsmc.recorders.mcap.ros1 import Ros1Message
from btsmc.recorders.mcap.scene import SceneWriter
from btsmc.recorders.mcap.topics import (
    BODY,
    ESTIMATE,
    IMU,
    POSITION,
    TRACKING,
    WIND,
    diagnostics_message,
    position_writer,
    sample_writer,
    sensing_writer,
    topic_name,
    with_wind,
)

CHUNK_SIZE = 1 << 20
"""target uncompressed chunk size [bytes] (the SDK's default)"""
LIVE_PORT = 8765
"""the WebSocket port of `btsmc run --live` (Foxglove's default), on 127.0.0.1 only"""
FLUSH_INTERVAL_S = 0.5
"""wall time between flushes of the current chunk to disk [s] (at most 1 s)"""
_FLUSH_CHECK_SAMPLES = 64
PARTIAL_SUFFIX = ".partial"


def log_file_name(scenario: Any, when: datetime | None = None) -> str:
    """`<scenario>_<controller>_<plant>[_ideal]_<UTC yyyymmddThhmmss>.mcap`; a character of the
    controller's name other than a letter, a digit, '_', '.' or '-' becomes '-'.

    Two runs in the same second get '-1', '-2', ... from `reserve_path`, so none overwrites
    another.
    """
    stamp = (when or datetime.now(UTC)).strftime("%Y%m%dT%H%M%S")
    actuation = "_ideal" if getattr(scenario, "actuation", "rotors") == "ideal" else ""
    controller = safe_name(scenario.controller)  # `pkg.mod:Class` too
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


class RawChannels(NamedTuple):
    """A started recorder's per-sample calls, for a writer that encodes the numeric messages
    itself (the compiled engine's bulk encoder, btsmc/single/encode.py): the raw log calls of
    /quad/tracking and /quad/diagnostics (None: no diagnostics), `(bytes, log time [ns])`;
    the 3-D topics' `publish_3d(sample, seq, ns)` every `every_3d`-th sample; and
    `flush_if_due()` every `check_every`-th."""

    log_tracking: Callable[[bytes, int], Any]
    log_diag: Callable[[bytes, int], Any] | None
    publish_3d: Callable[[Sample, int, int], None]
    every_3d: int
    check_every: int
    flush_if_due: Callable[[], None]


class McapRecorder:
    """The Recorder (btsmc/recorders/base.py) that logs one run to MCAP.

    Its topics are those of btsmc/recorders/mcap/topics.py and scene.py under `topic_prefix`,
    its metadata records those of metadata.py.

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
        self.raw: RawChannels | None = None
        """set by `start` when `record` writes only what they do (not live; no sensors, wind
        or position path): the per-sample calls a bulk writer may use instead of `record`"""
        self._channels: list[Any] = []
        self._closed = False

    @property
    def path(self) -> Path | None:
        """The file (its name is settled once the run starts); None when only serving live."""
        return self.log.path

    def topic(self, name: str) -> str:
        """The full topic name of `name` under this run's prefix."""
        return topic_name(self.prefix, name)

    # --- Recorder interface -------------------------------------------------------------------

    def start(self, info: RunInfo) -> None:
        log = self.log
        log.open()
        self.info = info
        self.wall_start = datetime.now(UTC)
        log.write_metadata(
            RUN_METADATA, run_metadata(info, self.prefix, self.frame_prefix, self.wall_start)
        )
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
        log_body = numeric("body", BODY)
        names = info.diagnostic_names
        log_diag = None
        if names:
            log_diag = numeric("diagnostics", diagnostics_message(info.controller, names)[0])
        write_sensing = None
        if info.sensing:  # /quad/estimate and /quad/imu (docs/sensing.md)
            write_sensing = sensing_writer(numeric("estimate", ESTIMATE), numeric("imu", IMU))
        period = info.sample_period_s
        scene = SceneWriter(
            self.prefix,
            self.frame_prefix,
            ctx,
            log_body,
            period,
            float(info.vehicle.get("arm_length_m", 0.225)),
            info.position_path,
        )
        self._channels += scene.channels
        self._wall_zero: float | None = None
        # look at the clock every 64 samples, or every 10 ms of simulated time if sooner
        check_every = max(1, min(_FLUSH_CHECK_SAMPLES, int(0.01 / period)))
        if not (log.live or info.sensing or info.position_path or info.wind):
            # `record` writes tracking, diagnostics and the 3-D topics only: so may a bulk writer
            self.raw = RawChannels(
                log_tracking, log_diag, scene.publish, scene.every_3d, check_every, log.flush_if_due
            )
        self.record = sample_writer(  # type: ignore[method-assign]
            self,
            log_tracking,
            log_diag,
            names,
            info.controller,
            scene.publish,
            scene.every_3d,
            check_every,
            log.flush_if_due,
            self._pace if log.live else None,
            write_sensing,
        )
        if info.position_path:  # a run that flies a position path: /quad/position too
            self.record = position_writer(numeric("position", POSITION), self.record)  # type: ignore[method-assign]
        if info.wind:  # /quad/wind only when the run has wind (docs/wind.md)
            self.record = with_wind(self.record, self, numeric("wind", WIND))  # type: ignore[method-assign]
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
        """Replaced by a closure at start (fast path, btsmc/recorders/mcap/topics.py)."""
        raise RuntimeError("record() before start()")

    def close(self, summary: RunSummary) -> None:
        if self._closed:
            return
        self._closed = True
        log = self.log
        if log.opened:
            log.write_metadata(
                SUMMARY_METADATA, summary_metadata(summary, self.prefix, self.samples)
            )
        for channel in self._channels:
            channel.close()
        self._channels.clear()
        if self._owns_log:
            log.close()
        else:
            log.flush()
