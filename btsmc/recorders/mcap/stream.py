"""Reading a run from its MCAP log in one pass, in batches, in memory that does not grow with it.

`LogStream(path, prefix)` opens the file and reads the run's metadata records (`header`, a
RunHeader as reader.py gives); `batches(("tracking", "diagnostics"))` then yields the run's
messages of those topics in log-time order, `batch_size` messages of one topic at a time, each
batch decoded into a numpy structured array as reader.py decodes a whole topic. Only the chunk
being read and one batch per topic are held, so `btsmc report` on a 600 s log needs the memory
of a 10 s one. The mcap library's indexed reader merges the chunks by log time (stable for
equal times), so every batch holds the messages in the order `read_log` sorts them into, and
sample times come out of `times_of` bit for bit as `read_log` computes them.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from mcap.reader import make_reader

from btsmc.recorders.mcap.metadata import run_info
from btsmc.recorders.mcap.reader import RunHeader, decode, message_dtype, run_records, times_of

BATCH_SIZE = 4096
"""messages of one topic decoded together [messages]"""


@dataclass(frozen=True)
class Batch:
    """Consecutive messages of one topic of the run."""

    topic: str
    """'tracking', 'diagnostics', 'body' (the name under <prefix>/quad/)"""
    rows: np.ndarray
    """one structured row per message, fields named by their dotted paths"""
    log_times_ns: np.ndarray
    """int64 [ns]"""
    t: np.ndarray
    """the samples' times [s], n * timestep as the loop computed them"""


class LogStream:
    """One run of a log, read once, front to back.

    `header.info.n_samples` is the number of tracking messages the file's statistics count
    (the samples it holds), or the run's planned count when the file has no statistics.
    """

    def __init__(self, path: Path | str, prefix: str | None = None) -> None:
        self.path = Path(path)
        self._file: BinaryIO = open(self.path, "rb")  # noqa: SIM115 (closed by close())
        try:
            self._reader = make_reader(self._file)
            prefix, run, summary = run_records(self._reader, self.path, prefix)
            self.prefix = prefix
            counted = self.message_count("tracking")
            n = counted if counted is not None else int(run.get("n_samples", "0"))
            self.header = RunHeader(self.path, prefix, run, summary, run_info(run, n))
        except BaseException:
            self._file.close()
            raise

    def topic(self, name: str) -> str:
        return f"{self.prefix}/quad/{name}"

    def message_count(self, name: str) -> int | None:
        """Messages of topic `name` by the file's statistics; None when it has none."""
        summary = self._reader.get_summary()
        if summary is None or summary.statistics is None:
            return None
        counts = summary.statistics.channel_message_counts
        topic = self.topic(name)
        return sum(counts.get(cid, 0) for cid, ch in summary.channels.items() if ch.topic == topic)

    def batches(
        self, names: Iterable[str] = ("tracking",), batch_size: int = BATCH_SIZE
    ) -> Iterator[Batch]:
        """The messages of topics `names`, in log-time order, as batches of one topic each."""
        wanted = {self.topic(name): name for name in names}
        dt = self.header.info.timestep_s
        pending: dict[str, tuple[list[bytes], list[int]]] = {}
        dtypes: dict[str, np.dtype] = {}

        def batch(name: str) -> Batch:
            datas, times = pending[name]
            ns = np.asarray(times, dtype=np.int64)
            out = Batch(name, decode(dtypes[name], datas), ns, times_of(ns, dt))
            pending[name] = ([], [])
            return out

        messages: Iterator[Any] = self._reader.iter_messages(
            topics=list(wanted), log_time_order=True
        )
        for schema, channel, message in messages:
            if channel.message_encoding != "ros1" or schema is None:
                continue
            name = wanted[channel.topic]
            if name not in pending:
                pending[name] = ([], [])
                dtypes[name] = message_dtype(schema.data.decode())
            datas, times = pending[name]
            datas.append(message.data)
            times.append(message.log_time)
            if len(datas) >= batch_size:
                yield batch(name)
        for name, (datas, _) in list(pending.items()):
            if datas:
                yield batch(name)

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> LogStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
