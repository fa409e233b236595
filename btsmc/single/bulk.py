"""The compiled engine's log in bulk: a chunk of kernel rows (btsmc/batch/single.py SAMPLE_*)
to the bytes of every /quad/tracking and /quad/diagnostics message of the chunk at once, handed
to the MCAP recorder's raw log calls in the loop's order (docs/engines.md, "How it works").

The per-sample path (btsmc/single/samples.py) builds the loop's `Sample` of every row and lets
the recorder pack it with `struct`; here the values of a chunk's tracking messages come from one
compiled call (btsmc/single/encode.py `tracking_values`: the loop's own reference and mixer
functions, so the loop's floats), are laid out in the ROS 1 wire format by a numpy structured
array (btsmc/recorders/mcap/ros1.py: fixed-size, little-endian, no padding), and cut into one
`bytes` per message. What is left per message is the SDK's log call itself. The 3-D topics
(/tf, /quad/body, /quad/scene, at <= 60 Hz) are written from the row's `Sample` on their
ticks, by the recorder's own scene writer.

`bulk_feed` is the one test of which path writes a run's log: the bulk path when every
recorder is an McapRecorder whose `record` writes only tracking, diagnostics and the 3-D topics
(`McapRecorder.raw`: no sensors, wind, position path, nor live serving), else None (the Sample
path writes it).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from btsmc.batch.single import SAMPLE_DIAG, SAMPLE_T
from btsmc.recorders.base import Recorder, RunInfo, Sample
from btsmc.recorders.mcap.ros1 import HEADER_FORMAT, Ros1Message
from btsmc.recorders.mcap.topics import NS_PER_S, TRACKING, diagnostics_message
from btsmc.recorders.mcap.writer import McapRecorder, RawChannels
from btsmc.single.encode import TRACKING_LAYOUT, TRACKING_VALUES, tracking_values

if len(TRACKING.field_paths) != TRACKING_VALUES or any(
    TRACKING.field_paths[i] != name for i, name in TRACKING_LAYOUT.items()
):  # tracking_values writes the columns in this order
    raise ImportError(f"btsmc/Tracking's fields are not {TRACKING_LAYOUT}")

_NUMPY_TYPES = {"I": "<u4", "d": "<f8", "?": "?"}
"""struct codes (ros1.py) as numpy types"""


class WireEncoder:
    """Many messages of one fixed-size ROS 1 type at once: `encode(header, values)` gives one
    `bytes` per message, the bytes `message.packer().pack(seq, sec, nsec, 0, *values)` gives.

    The wire layout (btsmc/recorders/mcap/ros1.py) as a packed numpy structured dtype: the
    Header's four uint32, then one field per run of fields of one primitive type."""

    def __init__(self, message: Ros1Message) -> None:
        codes = message.struct_format[1 + len(HEADER_FORMAT) :]
        self.runs = [(code, len(list(group))) for code, group in itertools.groupby(codes)]
        fields: list[tuple[str, Any, tuple[int, ...]]] = [("header", "<u4", (4,))]
        fields += [(f"run{k}", _NUMPY_TYPES[c], (n,)) for k, (c, n) in enumerate(self.runs)]
        self.dtype = np.dtype(fields)
        self.message_dtype = np.dtype((np.void, self.dtype.itemsize))

    def encode(self, header: np.ndarray, values: np.ndarray) -> list[bytes]:
        """header: (messages, 4) uint32 (seq, stamp sec, nsec, 0); values: (messages, fields)
        float64 in wire order (a bool as 1.0 or 0.0)."""
        out = np.empty(header.shape[0], self.dtype)
        out["header"] = header
        col = 0
        for k, (_, n) in enumerate(self.runs):
            out[f"run{k}"] = values[:, col : col + n]
            col += n
        return out.view(self.message_dtype).tolist()  # type: ignore[no-any-return]


class BulkFeed:
    """`feed(rows)`: a chunk of kernel rows as the MCAP recorders' messages, in the loop's
    order (per sample: tracking, diagnostics, then on a 3-D tick the 3-D topics), with the
    recorders' sample counts (the Header seq) and their flush checks.

    recorders: the started McapRecorders with their `raw` calls; refs, mx: the reference rows
    and the mixer's constants (`tracking_values`); diag_order: the diagnostics' columns in
    wire order (btsmc/recorders/mcap/topics.py `diagnostics_message`); sample_of: a row's
    `Sample` (for the 3-D topics)."""

    def __init__(
        self,
        recorders: Sequence[tuple[McapRecorder, RawChannels]],
        refs: np.ndarray,
        mx: np.ndarray,
        diag_message: Ros1Message,
        diag_order: Sequence[int],
        sample_of: Callable[[np.ndarray], Sample],
    ) -> None:
        self.recorders = list(recorders)
        self.refs = np.ascontiguousarray(refs)
        self.mx = np.ascontiguousarray(mx)
        self.tracking = WireEncoder(TRACKING)
        self.diagnostics = WireEncoder(diag_message)
        self.diag_columns = np.asarray([SAMPLE_DIAG + i for i in diag_order], dtype=np.intp)
        self.sample_of = sample_of

    def feed(self, rows: np.ndarray) -> None:
        n = rows.shape[0]
        values = np.empty((n, TRACKING_VALUES))
        tracking_values(rows, self.refs, self.mx, values)
        ns = np.rint(rows[:, SAMPLE_T] * 1e9).astype(np.int64)  # round(t * 1e9), half to even
        header = np.zeros((n, 4), dtype=np.uint32)
        header[:, 1], header[:, 2] = np.divmod(ns, NS_PER_S)
        times = ns.tolist()
        diag_values = rows[:, self.diag_columns]
        for rec, raw in self.recorders:
            seq0 = rec.samples
            header[:, 0] = np.arange(seq0, seq0 + n)
            tracks = self.tracking.encode(header, values)
            diags = None
            if raw.log_diag is not None:
                diags = self.diagnostics.encode(header, diag_values)
            rec.samples = seq0 + n
            _write(raw, rows, seq0, tracks, diags, times, self.sample_of)


def _write(
    raw: RawChannels,
    rows: np.ndarray,
    seq0: int,
    tracks: list[bytes],
    diags: list[bytes] | None,
    times: list[int],
    sample_of: Callable[[np.ndarray], Sample],
) -> None:
    """One recorder's messages of a chunk: the runs of plain samples by the SDK's log calls
    alone, the samples with a 3-D tick or a flush check (`sample_writer`'s) after their own."""
    n = len(tracks)
    events = sorted(
        set(range((-seq0) % raw.every_3d, n, raw.every_3d))
        | set(range((-seq0) % raw.check_every, n, raw.check_every))
    )
    log_tracking, log_diag = raw.log_tracking, raw.log_diag
    a = 0
    for e in [*events, n]:
        if diags is None or log_diag is None:
            for m, ns in zip(tracks[a : e + 1], times[a : e + 1], strict=True):
                log_tracking(m, ns)
        else:
            for m, d, ns in zip(tracks[a : e + 1], diags[a : e + 1], times[a : e + 1], strict=True):
                log_tracking(m, ns)
                log_diag(d, ns)
        if e == n:
            break
        seq = seq0 + e
        if seq % raw.every_3d == 0:
            raw.publish_3d(sample_of(rows[e]), seq, times[e])
        if seq % raw.check_every == 0:
            raw.flush_if_due()
        a = e + 1


def bulk_feed(
    recorders: Sequence[Recorder],
    info: RunInfo,
    refs: np.ndarray,
    mx: np.ndarray,
    sample_of: Callable[[np.ndarray], Sample],
) -> BulkFeed | None:
    """The bulk path for a run's started `recorders`, or None when the Sample path writes the
    log: the one test of the two (the module docstring says when).

    info: the run's RunInfo; refs, mx: its packed reference rows and mixer constants;
    sample_of: a kernel row's Sample, for the 3-D topics (btsmc/single/samples.py
    `SampleFeed.one`)."""
    raws = [(r, r.raw) for r in recorders if isinstance(r, McapRecorder) and r.raw is not None]
    if not raws or len(raws) != len(recorders):
        return None
    message, order = diagnostics_message(info.controller, info.diagnostic_names)
    return BulkFeed(raws, refs, mx, message, order, sample_of)  # type: ignore[arg-type]
