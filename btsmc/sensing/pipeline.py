"""The sensing of one run in the per-case loop: the plan, the sensor generator, the arrays
`sense_step` works on, and the `State` the controller sees (docs/sensing.md).

The sensor draws come from a generator of their own, seeded from the scenario's `seed` and the
stream number SENSOR_STREAM (numpy's SeedSequence of [seed, SENSOR_STREAM]), independent of the
disturbance noise (seeded by `seed` alone), so that a run without sensors draws exactly what it
drew before. One row of SENSOR_DRAWS per physics step, in blocks of BLOCK_ROWS rows, whether a
sensor samples or not: two controllers flown on one scenario see the same noise.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from btsmc.rotations import quat_from_euler
from btsmc.sensing.ekf import ESTIMATOR_COLS
from btsmc.sensing.ekf_plan import fill_ekf_plan
from btsmc.sensing.measure import (
    BIAS_COLS,
    M_ACCEL,
    M_GYRO,
    M_POSITION,
    MEASUREMENT_COLS,
    SENSOR_DRAWS,
)
from btsmc.sensing.noise import walk_sigma, white_sigma
from btsmc.sensing.spec import EstimatorSpec, SensorsSpec
from btsmc.sensing.step import (
    ERROR_COLS,
    ESTIMATOR_TRUTH,
    ESTIMATORS,
    P_ALT_STD,
    P_BANDWIDTH,
    P_DT,
    P_DT_IMU,
    P_ESTIMATOR,
    P_GRAVITY,
    P_HEADING_STD,
    P_HEADING_WEIGHT,
    P_K_ALT,
    P_K_HEADING,
    P_K_IMU,
    P_K_POSITION,
    P_KI,
    P_KP,
    P_LATENCY,
    P_POSITION_STD,
    P_SIGMAS,
    PLAN_COLS,
    seen_on_control_step,
    sense_step,
)
from btsmc.state import State

SENSOR_STREAM = 0x5E4502
"""the sensor generator's stream number beside the seed"""
BLOCK_ROWS = 4096
"""physics steps of sensor draws drawn at once (the disturbances' block size)"""

ESTIMATE_CHANNELS = ("phi", "theta", "psi", "phi_rate", "theta_rate", "psi_rate", "z", "z_rate")


def period_steps(rate_hz: float, timestep_s: float) -> int:
    """A sensor's sample period in whole physics steps: round(1 / (rate dt)), at least 1."""
    return max(1, round(1.0 / (rate_hz * timestep_s)))


def latency_steps(latency_s: float, timestep_s: float) -> int:
    """The latency in whole physics steps (a whole multiple, checked at load)."""
    return round(latency_s / timestep_s)


def sensing_plan(
    sensors: SensorsSpec, estimator: EstimatorSpec, timestep_s: float, gravity_m_s2: float
) -> np.ndarray:
    """The PLAN_COLS row `sense_step` reads (btsmc/sensing/step.py)."""
    plan = np.zeros(PLAN_COLS)
    plan[P_DT] = timestep_s
    plan[P_GRAVITY] = gravity_m_s2
    plan[P_LATENCY] = latency_steps(sensors.latency, timestep_s)
    plan[P_ESTIMATOR] = ESTIMATORS[estimator.type]
    plan[P_HEADING_WEIGHT] = estimator.heading_gain
    plan[P_KP] = estimator.attitude_gain
    plan[P_KI] = estimator.bias_gain
    plan[P_BANDWIDTH] = estimator.altitude_bandwidth
    imu = sensors.imu
    if imu is not None:
        k = period_steps(imu.rate, timestep_s)
        dt = k * timestep_s
        plan[P_K_IMU] = k
        plan[P_DT_IMU] = dt
        plan[P_SIGMAS : P_SIGMAS + 4] = (
            white_sigma(imu.gyro_noise_density, dt),
            walk_sigma(imu.gyro_bias_random_walk, dt),
            white_sigma(imu.accel_noise_density, dt),
            walk_sigma(imu.accel_bias_random_walk, dt),
        )
        if estimator.type == "ekf":
            fill_ekf_plan(plan, sensors, estimator, dt, gravity_m_s2)
    for spec, k_col, std_col in (
        (sensors.altimeter, P_K_ALT, P_ALT_STD),
        (sensors.heading, P_K_HEADING, P_HEADING_STD),
        (sensors.position, P_K_POSITION, P_POSITION_STD),
    ):
        if spec is not None:
            plan[k_col] = period_steps(spec.rate, timestep_s)
            plan[std_col] = spec.noise_std
    return plan


def sensor_generator(seed: int) -> np.random.Generator:
    """The run's sensor generator (the module's docstring)."""
    return np.random.default_rng([seed, SENSOR_STREAM])


class Sensing:
    """The sensors and estimator of one run, stepped by the loop once per physics step.

    `__call__(n, state)` runs `sense_step` and, on a control step, returns the `State` the
    controller sees (None on the steps between). `errors` keeps the running sums of the
    squared estimation errors, per ESTIMATE_CHANNELS, over the control steps."""

    def __init__(
        self,
        sensors: SensorsSpec,
        estimator: EstimatorSpec,
        timestep_s: float,
        control_substeps: int,
        gravity_m_s2: float,
        seed: int,
    ) -> None:
        self.sensors = sensors
        self.estimator = estimator
        self.plan = sensing_plan(sensors, estimator, timestep_s, gravity_m_s2)
        self.sub = control_substeps
        self.seed = seed
        self.truth = self.plan[P_ESTIMATOR] == ESTIMATOR_TRUTH
        self.reset()

    def reset(self) -> None:
        self._rng = sensor_generator(self.seed)
        self._block = np.zeros((0, SENSOR_DRAWS))
        self.bias = np.zeros(BIAS_COLS)
        self.held = np.zeros(MEASUREMENT_COLS)
        self.ring = np.zeros((int(self.plan[P_LATENCY]) + 1, MEASUREMENT_COLS))
        self.filt = np.zeros(ESTIMATOR_COLS)
        self._v_before = (0.0, 0.0, 0.0)
        self.errors = np.zeros(ERROR_COLS)
        self.seen: np.ndarray = self.held

    def __call__(self, n: int, state: State) -> State | None:
        row = n % BLOCK_ROWS
        if row == 0:
            self._block = self._rng.standard_normal((BLOCK_ROWS, SENSOR_DRAWS))
        out = sense_step(
            n,
            self.plan,
            state.quat_xyzw,
            state.body_rates,
            state.velocity,
            self._v_before,
            state.position,
            state.psi,
            self._block[row],
            self.bias,
            self.held,
            self.ring,
            self.filt,
        )
        self._v_before = state.velocity
        if n % self.sub:
            return None
        self.seen = seen = self.ring[out]
        if self.truth:
            return state
        est = tuple(
            map(float, seen_on_control_step(self.plan, self.filt, seen, state[1:9], self.errors))
        )
        return estimate_state(self.plan, self.filt, seen, state, est)

    def imu_reading(self) -> tuple[float, ...]:
        """The IMU reading the controller's estimate last used: gyro (3), accelerometer (3)."""
        return imu_of(self.seen)

    def metrics(self) -> dict[str, dict[str, Any]]:
        """The estimation metrics of the run so far (`estimation_metrics`)."""
        return estimation_metrics(self.truth, self.errors)


def estimate_state(plan: Any, filt: Any, seen: Any, state: State, est: tuple[float, ...]) -> State:
    """The `State` the controller sees on a control step: the estimator's output `est`
    (phi, theta, psi, their rates, z, z_rate) on the reading `seen` (MEASUREMENT_COLS), with
    the filter's state `filt` (FILTER_COLS) after it and the sensing plan `plan`, around the
    true `state` (docs/sensing.md#what-the-controller-sees). The per-case loop and the
    compiled engine's log (btsmc/single/extras.py) both build it here."""
    x, y, z, w = quat_from_euler(est[0], est[1], est[2])
    px, py = (seen[M_POSITION], seen[M_POSITION + 1]) if plan[P_K_POSITION] else (0.0, 0.0)
    p = seen[M_GYRO] - filt[4]
    q = seen[M_GYRO + 1] - filt[5]
    r = seen[M_GYRO + 2] - filt[6]
    return State(
        state.t,
        *est,
        (float(px), float(py), est[6]),
        (0.0, 0.0, est[7]),
        (x, y, z, w),
        (float(p), float(q), float(r)),
        state.rotor_speeds,  # the ESCs' measured speeds (docs/sensing.md#what-the-controller-sees)
    )


def imu_of(seen: Any) -> tuple[float, ...]:
    """The IMU reading in a row of readings `seen` (MEASUREMENT_COLS): gyro (3) [rad/s],
    accelerometer (3) [m/s^2]."""
    return tuple(float(v) for v in seen[M_GYRO : M_ACCEL + 3])


def estimation_metrics(truth: bool, errors: np.ndarray) -> dict[str, dict[str, Any]]:
    """{'estimation_rmse': {channel: RMSE of the estimate against the truth}} from the running
    sums `errors` (ERROR_COLS) over the control steps (docs/metrics.md#estimation); empty under
    the truth estimator or before the first control step."""
    count = float(errors[ERROR_COLS - 1])
    if truth or not count:
        return {}
    return {
        "estimation_rmse": {
            c: math.sqrt(float(s) / count)
            for c, s in zip(ESTIMATE_CHANNELS, errors[: ERROR_COLS - 1], strict=True)
        }
    }


def make_sensing(scenario: Any, gravity_m_s2: float) -> Sensing | None:
    """The scenario's sensing, or None when it has no `sensors:` (the controller reads the true
    state, as in the paper)."""
    spec = scenario.spec
    if spec.sensors is None:
        return None
    return Sensing(
        spec.sensors,
        spec.estimator if spec.estimator is not None else EstimatorSpec(type="complementary"),
        scenario.timestep_s,
        scenario.control_substeps,
        gravity_m_s2,
        scenario.seed,
    )
