"""One physics step of the sensing: the sensors that are due sample the true state, the readings
go into the latency ring, and the estimator takes the reading that comes out of it
(docs/sensing.md#timing).

`sense_step` is the only code that knows this order; the per-case loop (through
btsmc/sensing/pipeline.py) calls it as plain Python, and the batch compiles it (it is registered
with numba, `register_jitable`).
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from btsmc.sensing.ekf import (
    EKF_PLAN_COLS,
    INITIAL_BIAS_VAR,
    INITIAL_QUAT_VAR,
    INITIAL_Z_RATE_VAR,
    V_ALT,
    ekf_start,
    ekf_update,
)
from btsmc.sensing.filters import complementary_update, filter_output, filter_start
from btsmc.sensing.measure import (
    M_ALT,
    M_POSITION,
    finite_difference,
    sample_imu,
    sample_scalars,
)

# the sensing plan as one row: the sensors' periods in physics steps (0: absent), the latency
# in physics steps, the estimator (0 truth, 1 complementary, 2 ekf), its gains, gravity
# [m/s^2], the physics step [s], the IMU's sample period [s], the scalar sensors' noise std,
# and the discrete IMU sigmas (gyro white, gyro walk, accel white, accel walk)
(
    P_K_IMU, P_K_ALT, P_K_HEADING, P_K_POSITION, P_LATENCY, P_ESTIMATOR, P_HEADING_WEIGHT,
    P_KP, P_KI, P_BANDWIDTH, P_GRAVITY, P_DT, P_DT_IMU, P_ALT_STD, P_HEADING_STD,
    P_POSITION_STD, P_SIGMAS,
) = range(17)  # fmt: skip
P_EKF = P_SIGMAS + 4
"""then the ekf's noise variances (btsmc/sensing/ekf.py's V_* columns)"""
PLAN_COLS = P_EKF + EKF_PLAN_COLS
ESTIMATOR_TRUTH, ESTIMATOR_COMPLEMENTARY, ESTIMATOR_EKF = 0, 1, 2
ESTIMATORS = {
    "truth": ESTIMATOR_TRUTH,
    "complementary": ESTIMATOR_COMPLEMENTARY,
    "ekf": ESTIMATOR_EKF,
}
ERROR_COLS = 9
"""the estimation errors' running sums: the squared error per State field 1..8 (phi, theta,
psi, their rates, z, z_rate), then the number of control steps"""


@register_jitable
def _due(n: int, k: float) -> bool:
    return k > 0.0 and n % int(k) == 0


@register_jitable
def sense_step(
    n: int,
    plan: np.ndarray,
    quat_xyzw: tuple[float, float, float, float],
    body_rates: tuple[float, float, float],
    velocity: tuple[float, float, float],
    velocity_before: tuple[float, float, float],
    position: tuple[float, float, float],
    psi: float,
    draws: np.ndarray,
    bias: np.ndarray,
    held: np.ndarray,
    ring: np.ndarray,
    filt: np.ndarray,
) -> int:
    """Physics step n of the sensing; returns the ring row the controller reads at step n.

    `held`: the sensors' current readings (MEASUREMENT_COLS), `ring`: the last latency + 1 of
    them, one row per physics step, `filt`: the estimator's state (ESTIMATOR_COLS), `bias`: the
    IMU's true biases, `draws`: this step's SENSOR_DRAWS standard normals."""
    dt = plan[P_DT]
    acc = (0.0, 0.0, 0.0)
    if n > 0:
        acc = finite_difference(velocity, velocity_before, dt)
    if _due(n, plan[P_K_IMU]):
        sigmas = (
            plan[P_SIGMAS], plan[P_SIGMAS + 1], plan[P_SIGMAS + 2], plan[P_SIGMAS + 3],
        )  # fmt: skip
        sample_imu(quat_xyzw, body_rates, acc, plan[P_GRAVITY], sigmas, bias, draws, held)
    if _due(n, plan[P_K_ALT]):
        sample_scalars(0, position[2], psi, position, plan[P_ALT_STD], draws, held)
    if _due(n, plan[P_K_HEADING]):
        sample_scalars(1, position[2], psi, position, plan[P_HEADING_STD], draws, held)
    if _due(n, plan[P_K_POSITION]):
        sample_scalars(2, position[2], psi, position, plan[P_POSITION_STD], draws, held)
        if plan[P_K_ALT] == 0.0:  # no altimeter: the position's z is the z filter's input
            held[M_ALT] = held[M_POSITION + 2]
    size = ring.shape[0]
    if n == 0:
        for i in range(size):
            ring[i, :] = held
        if plan[P_ESTIMATOR] != ESTIMATOR_TRUTH:
            filter_start(filt, held, plan[P_K_HEADING] > 0.0)
        if plan[P_ESTIMATOR] == ESTIMATOR_EKF:
            ekf_start(
                filt,
                INITIAL_QUAT_VAR,
                plan[P_EKF + V_ALT],
                INITIAL_Z_RATE_VAR,
                INITIAL_BIAS_VAR,
            )
    else:
        ring[n % size, :] = held
    out = (n - int(plan[P_LATENCY])) % size
    d = n - int(plan[P_LATENCY])
    if plan[P_ESTIMATOR] == ESTIMATOR_COMPLEMENTARY and d > 0 and d % int(plan[P_K_IMU]) == 0:
        complementary_update(
            filt,
            ring[out],
            plan[P_HEADING_WEIGHT] if plan[P_K_HEADING] > 0.0 else 0.0,
            plan[P_KP],
            plan[P_KI],
            plan[P_GRAVITY],
            plan[P_BANDWIDTH],
            plan[P_DT_IMU],
        )
    elif plan[P_ESTIMATOR] == ESTIMATOR_EKF and d > 0 and d % int(plan[P_K_IMU]) == 0:
        ekf_update(
            filt,
            ring[out],
            d,
            int(plan[P_K_IMU]),
            plan[P_K_ALT] if plan[P_K_ALT] > 0.0 else plan[P_K_POSITION],
            plan[P_K_HEADING],
            plan[P_EKF : P_EKF + EKF_PLAN_COLS],
            plan[P_GRAVITY],
            plan[P_DT_IMU],
        )
    return out


@register_jitable
def seen_on_control_step(
    plan: np.ndarray,
    filt: np.ndarray,
    seen: np.ndarray,
    truth: tuple[float, float, float, float, float, float, float, float],
    errors: np.ndarray,
) -> tuple[float, float, float, float, float, float, float, float]:
    """What the controller sees on a control step: (phi, theta, psi, their rates, z, z_rate),
    the estimator's output on the reading `seen` (the ring row `sense_step` returned), or
    `truth` itself under the truth estimator; the squared errors against `truth` are added to
    `errors` (ERROR_COLS)."""
    if plan[P_ESTIMATOR] == ESTIMATOR_TRUTH:
        return truth
    est = filter_output(filt, seen)
    for i in range(8):
        e = est[i] - truth[i]
        errors[i] += e * e
    errors[8] += 1.0
    return est
