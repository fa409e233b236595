"""The feature columns of the compiled engine's rows (btsmc/batch/single.py EXTRA_*): where the
kernels write the wind, the position loop's held output and the sensing of a logged control
step, and the `Sample` fields the per-case loop (btsmc/loop.py) hands its recorders from them:
`disturbance.wind`, `ref` and `position_ref` (a position path), `estimate` and `imu`
(sensors). A run without these features has no such columns and none of this runs.

The values Python computes here are the loop's own computations on the same numbers: the
position loop's Reference from its held output and the path's point (btsmc/position/outer.py
`PositionLoop.reference_at`), the estimate's State from the estimator's output, reading and
filter (btsmc/sensing/pipeline.py `estimate_state`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from btsmc.batch.single import (
    AIR_COLS,
    EST_COLS,
    EXTRA_AIR,
    EXTRA_HELD,
    EXTRA_SENSED,
    EXTRA_SLOTS,
    HELD_COLS,
    SENSED_COLS,
)
from btsmc.sensing.filters import FILTER_COLS
from btsmc.sensing.measure import MEASUREMENT_COLS
from btsmc.sensing.pipeline import estimate_state, imu_of
from btsmc.state import Disturbance, Reference, State

if TYPE_CHECKING:
    from btsmc.loop import Rig
    from btsmc.recorders.base import Sample


class RowExtras:
    """The feature columns of one run's rows, from column `first` on (after the diagnostics).

    `slots` is the kernels' `extra` argument; `cols` the columns added; `reference(v)` the
    Reference of a row (a list of floats) when a position loop sets it, else None; `fill`
    sets a Sample's feature fields from its row."""

    def __init__(self, rig: Rig, first: int) -> None:
        self.slots = np.full(EXTRA_SLOTS, -1, dtype=np.int64)
        self.first = first
        col = first
        self.air = -1
        if rig.wind is not None:
            self.air = self.slots[EXTRA_AIR] = col
            col += AIR_COLS
        self.position = rig.position
        self.held = -1
        if self.position is not None:
            self.held = self.slots[EXTRA_HELD] = col
            col += HELD_COLS
        self.sensing = rig.sensing
        self.sensed = -1
        if self.sensing is not None:
            self.sensed = self.slots[EXTRA_SENSED] = col
            col += SENSED_COLS
        self.cols = col - first

    @property
    def on(self) -> bool:
        """Whether the run flies any of the features (the rows have feature columns)."""
        return self.cols > 0

    def reference(self, v: list[float]) -> tuple[Reference, tuple[float, float, float]] | None:
        """The position loop's Reference at the row's t and the path's point [m], or None
        without a position path."""
        if self.position is None:
            return None
        h = self.held
        return self.position.reference_at(v[0], tuple(v[h : h + HELD_COLS]))  # type: ignore[arg-type]

    def fill(self, sample: Sample, v: list[float], state: State) -> None:
        """The feature fields of `sample`, the row `v` of the true `state`."""
        if self.air >= 0:
            d = sample.disturbance
            a = self.air
            sample.disturbance = Disturbance(d.torque_body, d.force_z, (v[a], v[a + 1], v[a + 2]))
        if self.held >= 0:
            ref, point = self.reference(v)  # type: ignore[misc]
            sample.ref = ref
            sample.position_ref = point
        if self.sensing is not None:
            s = self.sensed
            seen = v[s + EST_COLS : s + EST_COLS + MEASUREMENT_COLS]
            filt = v[
                s + EST_COLS + MEASUREMENT_COLS : s + EST_COLS + MEASUREMENT_COLS + FILTER_COLS
            ]
            if self.sensing.truth:  # the controller sees the true state
                sample.estimate = state
            else:
                est = tuple(v[s : s + EST_COLS])
                sample.estimate = estimate_state(self.sensing.plan, filt, seen, state, est)
            sample.imu = imu_of(seen)
