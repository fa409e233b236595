"""Position metrics, accumulated as the run goes, only for a run with a position path
(docs/metrics.md#position):

  position_rmse         sqrt(mean(e^2)) per axis x, y, z, e = p - p_r [m], and `path`: the
                        distance |p - p_r| to the reference point [m]
  position_max_error    max |e| per axis, and the largest distance [m]
  position_final_error  |e| at the last sample per axis, and the last distance [m]

over every control sample of the run, like the channel metrics (btsmc/metrics.py).
"""

from __future__ import annotations

import math
from collections.abc import MutableSequence, Sequence
from typing import Any

from numba.extending import register_jitable

POSITION_METRIC_NAMES = ("position_rmse", "position_max_error", "position_final_error")
AXES = ("x", "y", "z", "path")
# the accumulator row: per axis (x, y, z, path) the sum of e^2, the max |e|, the last |e|; count
PM_SUM_SQ, PM_MAX, PM_LAST, PM_COUNT = 0, 4, 8, 12
POSITION_METRIC_COLS = 13


def new_position_accumulator() -> list[float]:
    return [0.0] * POSITION_METRIC_COLS


@register_jitable
def position_accumulate(
    acc: MutableSequence[float], p: Sequence[float], r: Sequence[float]
) -> None:
    """Add one sample: the position p and the reference point r [m] (x, y, z)."""
    ex, ey, ez = abs(p[0] - r[0]), abs(p[1] - r[1]), abs(p[2] - r[2])
    errors = (ex, ey, ez, math.sqrt(ex * ex + ey * ey + ez * ez))
    for i in range(4):  # x, y, z, path: the sum of squares, the max, the last
        e = errors[i]
        acc[PM_SUM_SQ + i] += e * e
        if e > acc[PM_MAX + i]:
            acc[PM_MAX + i] = e
        acc[PM_LAST + i] = e
    acc[PM_COUNT] += 1.0


def position_result(acc: Sequence[float]) -> dict[str, dict[str, Any]]:
    """The POSITION_METRIC_NAMES of an accumulator row, per axis x, y, z and `path`."""
    n = max(acc[PM_COUNT], 1.0)
    return {
        "position_rmse": {a: math.sqrt(acc[PM_SUM_SQ + i] / n) for i, a in enumerate(AXES)},
        "position_max_error": {a: float(acc[PM_MAX + i]) for i, a in enumerate(AXES)},
        "position_final_error": {a: float(acc[PM_LAST + i]) for i, a in enumerate(AXES)},
    }


def position_table(metrics: dict[str, dict[str, Any]]) -> str:
    """The position metrics as a table, one row per axis and `path` [m]; '' without them."""
    if POSITION_METRIC_NAMES[0] not in metrics:
        return ""
    heads = ("position", "rmse [m]", "max error [m]", "final error [m]")
    rows = [f"{heads[0]:<14}" + "".join(f"{h:>18}" for h in heads[1:])]
    for axis in AXES:
        values = [metrics[name][axis] for name in POSITION_METRIC_NAMES]
        cells = "".join(f"{v:>18.6g}" if v is not None else f"{'-':>18}" for v in values)
        rows.append(f"{axis:<14}{cells}")
    return "\n".join(rows)


class PositionReplay:
    """The position metrics of a logged run, from its /quad/position rows (`btsmc report`,
    btsmc/report.py): the same accumulator, fed the logged reference and state."""

    def __init__(self) -> None:
        self._acc = new_position_accumulator()

    def add(self, rows: Any) -> None:
        """One batch of /quad/position messages (a structured array: reference.x .. state.z)."""
        ref = [rows[f"reference.{a}"].tolist() for a in "xyz"]
        pos = [rows[f"state.{a}"].tolist() for a in "xyz"]
        acc = self._acc
        for rx, ry, rz, px, py, pz in zip(*ref, *pos, strict=True):
            position_accumulate(acc, (px, py, pz), (rx, ry, rz))

    def result(self) -> dict[str, dict[str, Any]]:
        return position_result(self._acc)
