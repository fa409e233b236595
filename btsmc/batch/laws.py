"""The loop's laws, compiled with numba for the batch kernels: the very functions the per-case
loop calls, from their own domain modules (docs/batch.md).

Each law is written once, as a plain Python function over floats, tuples and sequences, in the
module of its domain; the per-case loop calls it as it is, and this module registers it with
numba (`register_jitable`), so that a kernel that calls it compiles that same source. The
batch's numbers equal the per-case loop's bit for bit because they are the same arithmetic:

  btsmc/signals.py               constant_at, step_at, sine_at, ramp_at; disturbance_sum
  btsmc/controllers/base.py      input_gains (g_i of Eq. 14)
  btsmc/controllers/pid.py       pid_law, pid_unwind (conditional integration)
  btsmc/controllers/smc.py       nominal_drift, smc_law (with BTSMC's switching function)
  btsmc/mixer.py                 mix (Eq. 11, the clip and the priority allocation), prioritise,
                                 realised_u (Eq. 10), given_up, channel_given_up,
                                 mixer_outputs (what the log's tracking message records)
  btsmc/health.py                healthy (the runaway bounds)
  btsmc/envelope.py              inside (the flight envelope)
  btsmc/metrics.py               accumulate (RunMetrics.add)

BTSMC's own law is btsmc/controllers/btsmc_law.py's `btsmc_law`, compiled there. The functions
below only adapt the kernels' array rows to those laws. Row layouts are named by the domain
modules' column constants (btsmc/batch/pack.py fills them).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.extending import register_jitable

from btsmc.controllers.base import MODEL_COLS, input_gains
from btsmc.controllers.pid import MEMORY_COLS, pid_law, pid_unwind
from btsmc.controllers.smc import GAIN_COLS, nominal_drift, smc_law, switching_function
from btsmc.envelope import ENV_COLS, inside
from btsmc.health import healthy as healthy_state
from btsmc.metrics import (
    M_COUNT,
    M_LAST_OUT,
    METRIC_COLS,
    STEP_COLS,
    accumulate,
)
from btsmc.mixer import (
    MIX_COLS,
    channel_given_up,
    given_up,
    mix,
    mixer_outputs,
    prioritise,
    realised_u,
)
from btsmc.signals import (
    PUSH_COLS,
    REF_COLS,
    REF_RAMP,
    REF_SINE,
    REF_STEP,
    constant_at,
    disturbance_sum,
    ramp_at,
    sine_at,
    step_at,
)
from btsmc.state import Vec3, Vec4

LAWS = (
    constant_at,
    step_at,
    sine_at,
    ramp_at,
    disturbance_sum,
    input_gains,
    pid_law,
    pid_unwind,
    nominal_drift,
    switching_function,
    smc_law,
    given_up,
    channel_given_up,
    prioritise,
    mix,
    realised_u,
    mixer_outputs,
    healthy_state,
    inside,
    accumulate,
)
"""the domain modules' laws the kernels compile in (each registered with numba below)"""

for _law in LAWS:
    register_jitable(_law)

__all__ = [
    "ENV_COLS",
    "GAIN_COLS",
    "LAWS",
    "MEMORY_COLS",
    "METRIC_COLS",
    "MIX_COLS",
    "MODEL_COLS",
    "M_COUNT",
    "M_LAST_OUT",
    "PUSH_COLS",
    "REF_COLS",
    "STEP_COLS",
    "disturbance",
    "healthy",
    "metrics_add",
    "reference",
]


@njit(cache=True)
def reference(ref: np.ndarray, t: float) -> Vec3:
    """(value, rate, acceleration) of one channel's reference at t [s]; `ref` is its REF_COLS
    row (btsmc/signals.py `Signal.row`)."""
    kind = ref[0]
    if kind == REF_STEP:
        return step_at(ref[1], ref[2], ref[3], t)
    if kind == REF_SINE:
        return sine_at(ref[1], ref[2], ref[3], ref[4], t)
    if kind == REF_RAMP:
        return ramp_at(ref[1], ref[2], ref[3], t)
    return constant_at(ref[1], t)


disturbance = njit(cache=True)(disturbance_sum)
"""btsmc/signals.py's disturbance_sum compiled: (tau_x, tau_y, tau_z [N m], f_z [N]) at t [s]
from the (pushes, PUSH_COLS) rows and this step's (noise pushes,) standard normal draws"""


@njit(cache=True)
def _step_row(p: np.ndarray) -> tuple[int, float, float, float, float]:
    return (int(p[0]), p[1], p[2], p[3], p[4])


@njit(cache=True)
def metrics_add(
    acc: np.ndarray,
    plan: np.ndarray,
    t: float,
    x: Vec4,
    r: Vec4,
    u: Vec4,
    saturated: bool,
) -> None:
    """btsmc/metrics.py's `accumulate`: one control sample into the (METRIC_COLS,) row `acc`,
    with the (4, STEP_COLS) step plan `plan` (rows of channel -1 are padding); t [s]; x and
    r: phi, theta, psi [rad], z [m] and their references; u: the commanded u1..u4."""
    rows = (_step_row(plan[0]), _step_row(plan[1]), _step_row(plan[2]), _step_row(plan[3]))
    accumulate(acc, rows, t, x, r, u, saturated)


@njit(cache=True)
def healthy(
    phi: float,
    theta: float,
    psi: float,
    dphi: float,
    dtheta: float,
    dpsi: float,
    z: float,
    dz: float,
) -> bool:
    """btsmc/health.py's `healthy` on the state phi, theta, psi [rad], their rates [rad/s],
    z [m] and z' [m/s]: finite and within the runaway bounds."""
    return healthy_state((0.0, phi, theta, psi, dphi, dtheta, dpsi, z, dz))
