"""The compiled engine's logged samples back as the loop's `Sample`, handed to the recorders on a
writer thread, chunk by chunk, while the kernel flies the next chunk (docs/engines.md).

A kernel row (btsmc/batch/single.py SAMPLE_*) holds the State, u and the disturbance of one
logged control step, and the controller's diagnostics; the reference and the mixer's output are
pure functions of t and u, so they are computed here by the rig's own `ReferenceSet` and
`Mixer`: the recorders see the very values the per-case loop hands them, and write the same
bytes.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from btsmc.batch.single import SAMPLE_DIAG, SAMPLE_DIST, SAMPLE_STATE, SAMPLE_U
from btsmc.recorders.base import Sample
from btsmc.state import Disturbance, State

if TYPE_CHECKING:
    from btsmc.single.extras import RowExtras

QUEUE_CHUNKS = 4
"""chunks waiting for the writer at most (memory stays flat in the run's length)"""

_S = SAMPLE_STATE


class SampleFeed:
    """Turns kernel rows into Samples for `record` callables: `feed(rows)` one chunk.

    references: the rig's ReferenceSet; mixer: its Mixer; array_diagnostics: True when the
    controller's diagnostics are a float64 array (BTSMC: the recorders then get an array view,
    as from the loop), False for a list of floats; extras: the rows' feature columns (wind,
    position path, sensors: btsmc/single/extras.py), None when the run flies none."""

    def __init__(
        self,
        record: Sequence[Callable[[Sample], None]],
        references: Callable[[float], Any],
        mixer: Callable[[Any], Any],
        array_diagnostics: bool,
        extras: RowExtras | None = None,
    ) -> None:
        self.record = list(record)
        self.references = references
        self.mixer = mixer
        self.array_diagnostics = array_diagnostics
        self.sample: Sample | None = None
        self.extras = extras if extras is not None and extras.on else None
        self.diag_end = self.extras.first if self.extras is not None else None

    def one(self, row: np.ndarray) -> Sample:
        """The Sample of one kernel row (a new one: what the loop hands over at that step)."""
        v = row.tolist()
        t = v[0]
        u = (v[SAMPLE_U], v[SAMPLE_U + 1], v[SAMPLE_U + 2], v[SAMPLE_U + 3])
        d = SAMPLE_DIST
        end = self.diag_end
        diag: Any = row[SAMPLE_DIAG:end] if self.array_diagnostics else v[SAMPLE_DIAG:end]
        state = _state(v)
        sample = Sample(
            t,
            state,
            self.references(t),
            u,
            self.mixer(u),
            Disturbance((v[d], v[d + 1], v[d + 2]), v[d + 3]),
            diag,
        )
        if self.extras is not None:  # wind, a position path, sensors
            self.extras.fill(sample, v, state)
        return sample

    def feed(self, rows: np.ndarray) -> None:
        """Every row of a chunk, in order, to every recorder."""
        record = self.record
        one = self.one
        for i in range(rows.shape[0]):
            sample = one(rows[i])
            for fn in record:
                fn(sample)


def _state(v: list[float]) -> State:
    s = _S
    return State(
        v[s],
        v[s + 1],
        v[s + 2],
        v[s + 3],
        v[s + 4],
        v[s + 5],
        v[s + 6],
        v[s + 7],
        v[s + 8],
        (v[s + 9], v[s + 10], v[s + 11]),
        (v[s + 12], v[s + 13], v[s + 14]),
        (v[s + 15], v[s + 16], v[s + 17], v[s + 18]),
        (v[s + 19], v[s + 20], v[s + 21]),
        (v[s + 22], v[s + 23], v[s + 24], v[s + 25]),
    )


class Feed(Protocol):
    """What writes a chunk of kernel rows to the recorders: `SampleFeed`, or the bulk encoder's
    `BulkFeed` (btsmc/single/encode.py)."""

    def feed(self, rows: np.ndarray) -> None: ...


class ChunkWriter:
    """`feed.feed` on a thread of its own: `put(rows)` hands over a chunk (a copy is taken),
    `close()` waits for every chunk to be written and raises what the writer raised."""

    def __init__(self, feed: Feed) -> None:
        self.feed = feed
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(QUEUE_CHUNKS)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="btsmc-log-writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            rows = self._queue.get()
            if rows is None:
                return
            if self._error is not None:
                continue  # drain: the main thread raises it
            try:
                self.feed.feed(rows)
            except BaseException as exc:  # handed to the main thread by put/close
                self._error = exc

    def put(self, rows: np.ndarray) -> None:
        if self._error is not None:
            raise self._error
        if rows.shape[0]:
            self._queue.put(rows.copy())

    def close(self) -> None:
        """Write what is queued, then stop the thread; re-raise the writer's exception."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        if self._error is not None:
            raise self._error
