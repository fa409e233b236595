"""The sensing of a block of cases (docs/sensing.md): the arrays btsmc/sensing/step.py's
`sense_step` and `seen_on_control_step` work on, one row per case, and the per-case sensor
generators that fill the draws block by block exactly as btsmc/sensing/pipeline.py's `Sensing`
does per case (one row of SENSOR_DRAWS per physics step, BLOCK_ROWS rows at a time; a block the
run's end cuts short gets only its first rows, `BlockSensing.fill`).

A block's cases all have sensors or all have none, and share one latency (btsmc/batch/pack.py
`group_key`), so the ring has one shape.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from btsmc.sensing.ekf import ESTIMATOR_COLS
from btsmc.sensing.measure import BIAS_COLS, MEASUREMENT_COLS, SENSOR_DRAWS
from btsmc.sensing.pipeline import (
    BLOCK_ROWS,
    EstimatorSpec,
    estimation_metrics,
    latency_steps,
    sensing_plan,
    sensor_generator,
)
from btsmc.sensing.step import (
    ERROR_COLS,
    ESTIMATOR_TRUTH,
    P_ESTIMATOR,
    PLAN_COLS,
    seen_on_control_step,
)
from btsmc.state import Vec4


class SensingCases(NamedTuple):
    """The sensing of every case of a block (each array one row per case, in place but `on`
    and `plan`).

    on: whether the block's cases have sensors (none of it is read when False); plan:
    (cases, PLAN_COLS); bias: (cases, BIAS_COLS) the IMU's true biases; held: (cases,
    MEASUREMENT_COLS) the sensors' held readings; ring: (cases, latency + 1,
    MEASUREMENT_COLS); filt: (cases, ESTIMATOR_COLS) the estimator; v_before: (cases, 3) the
    velocity of the step before [m/s]; errors: (cases, ERROR_COLS) the estimation errors'
    sums; draws: (cases, BLOCK_ROWS, SENSOR_DRAWS) this block's standard normal draws.
    """

    on: bool
    plan: np.ndarray
    bias: np.ndarray
    held: np.ndarray
    ring: np.ndarray
    filt: np.ndarray
    v_before: np.ndarray
    errors: np.ndarray
    draws: np.ndarray


@register_jitable
def seen_channels(
    sensing: SensingCases, c: int, row: int, xs: Vec4, dxs: Vec4
) -> tuple[Vec4, Vec4]:
    """Case c's control step: the (phi, theta, psi, z) and their rates the controller sees.
    With sensors (sensing.on), the estimate from the ring row `row` `sense_step` returned,
    against the true xs, dxs (the estimation errors added up in sensing.errors); without, the
    true xs, dxs themselves."""
    if not sensing.on:
        return xs, dxs
    truth = (xs[0], xs[1], xs[2], dxs[0], dxs[1], dxs[2], xs[3], dxs[3])
    e = seen_on_control_step(
        sensing.plan[c], sensing.filt[c], sensing.ring[c, row], truth, sensing.errors[c]
    )
    return (e[0], e[1], e[2], e[6]), (e[3], e[4], e[5], e[7])


def sensing_key(scenario: object) -> tuple[int, ...] | None:
    """What a block's cases must share of their sensing: None without sensors, else the
    latency in physics steps (the ring's shape)."""
    spec = scenario.spec  # type: ignore[attr-defined]
    if spec.sensors is None:
        return None
    return (latency_steps(spec.sensors.latency, scenario.timestep_s),)  # type: ignore[attr-defined]


class BlockSensing:
    """The SensingCases of a block and its per-case sensor generators."""

    def __init__(self, scenarios: list, gravity_m_s2: np.ndarray) -> None:
        n = len(scenarios)
        key = sensing_key(scenarios[0])
        self.on = key is not None
        size = key[0] + 1 if key is not None else 1
        rows = n if self.on else 1
        plan = np.zeros((rows, PLAN_COLS))
        self.rngs = []
        if self.on:
            for i, sc in enumerate(scenarios):
                spec = sc.spec
                estimator = spec.estimator or EstimatorSpec(type="complementary")
                plan[i] = sensing_plan(spec.sensors, estimator, sc.timestep_s, gravity_m_s2[i])
                self.rngs.append(sensor_generator(sc.seed))
        self.truth = [bool(p[P_ESTIMATOR] == ESTIMATOR_TRUTH) for p in plan]
        self.cases = SensingCases(
            self.on,
            plan,
            np.zeros((rows, BIAS_COLS)),
            np.zeros((rows, MEASUREMENT_COLS)),
            np.zeros((rows, size, MEASUREMENT_COLS)),
            np.zeros((rows, ESTIMATOR_COLS)),
            np.zeros((rows, 3)),
            np.zeros((rows, ERROR_COLS)),
            np.zeros((rows, BLOCK_ROWS if self.on else 1, SENSOR_DRAWS)),
        )

    def fill(self, i: int, rows: int = BLOCK_ROWS) -> None:
        """Case i's draws of the next `rows` (at most BLOCK_ROWS) physics steps, into
        draws[i, :rows]: the first `rows` rows of the BLOCK_ROWS the per-case loop draws at once
        (numpy fills an array in order, one standard normal after the other), so that a block
        the run's end cuts short draws only the rows it reads. numpy lets go of the GIL while it
        fills: the batch's threads draw their own cases' rows side by side."""
        self.rngs[i].standard_normal(out=self.cases.draws[i, :rows])

    def next_block(self, rows: int = BLOCK_ROWS) -> None:
        """The next `rows` (at most BLOCK_ROWS) physics steps' draws of every case (`fill`)."""
        for i in range(len(self.rngs)):
            self.fill(i, rows)

    def metrics(self, j: int) -> dict:
        """Case j's estimation metrics (empty without sensors)."""
        if not self.on:
            return {}
        return estimation_metrics(self.truth[j], self.cases.errors[j])
