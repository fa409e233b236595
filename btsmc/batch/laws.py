"""One case's per-step pieces, compiled with numba: references, disturbances, the mixer, the PID
and SMC laws, the numeric health check and the metrics' accumulation.

Each function is the scalar arithmetic of its interpreted original, written in the same order
(so that the batch's numbers equal the per-case loop's bit for bit):

  reference        btsmc/signals.py Step, Sine, Ramp, Constant (`at`)
  disturbance      btsmc/signals.py DisturbanceSet.__call__ (noise draws come in as an argument)
  mix_clip         btsmc/mixer.py Mixer.__call__ (clamp to [0, w_max^2] with limits on)
  pid_law          btsmc/controllers/pid.py PIDController.__call__
  smc_law          btsmc/controllers/smc.py SMCController.__call__
  input_gains      btsmc/controllers/base.py Controller.input_gains
  healthy          btsmc/health.py check_state's test (a case that fails it is re-run per case,
                   which gives the exact message)
  metrics_add      btsmc/metrics.py RunMetrics.add

BTSMC's own law is btsmc/controllers/btsmc_law.py's `btsmc_law`, called as it is. Array layouts
are named by the column constants below (btsmc/batch/pack.py fills them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from btsmc.controllers.btsmc_law import switching
from btsmc.health import MAX_POSITION_M, MAX_RATE_RAD_S, MAX_SPEED_M_S, MAX_YAW_RAD

# references: ref[channel, :] = kind, then up to four parameters
REF_CONSTANT, REF_STEP, REF_SINE, REF_RAMP = 0, 1, 2, 3
REF_COLS = 5

# disturbance pushes: push[j, :]
P_CHANNEL, P_KIND, P_START, P_END, P_MAG, P_AMP, P_OMEGA, P_PHASE, P_STD, P_NOISE = range(10)
PUSH_COLS = 10
PUSH_NONE, PUSH_STEP, PUSH_PULSE, PUSH_SINE, PUSH_NOISE = -1, 0, 1, 2, 3

# the mixer: mix[:] = a, b, c, s1..s4, w_max^2, limits (1.0 on)
MIX_COLS = 9

# the controllers' nominal model: f1..f9, b1, b2, b3, gravity, mass (btsmc/dynamics.py)
F1, F2, F3, F4, F5, F6, F7, F8, F9, B1, B2, B3, GRAVITY, MASS = range(14)
MODEL_COLS = 14

# controller constants: PID kp(4) ki(4) kd(4); SMC c(4) k(4) inv_layer(4) kind nominal
GAIN_COLS = 14

# metrics' accumulator, per case
M_SUM_SQ, M_MAX, M_LAST, M_EFFORT, M_VAR, M_U_PREV = 0, 4, 8, 12, 16, 20
M_HAS_PREV, M_T_FIRST, M_T_PREV, M_SATURATED, M_COUNT = 24, 25, 26, 27, 28
M_EXCESS, M_LAST_OUT, M_OUT_NOW = 29, 33, 37
METRIC_COLS = 41
# step plan per channel: is_step, final, direction, band, start
STEP_COLS = 5


@njit(cache=True)
def reference(ref: np.ndarray, t: float) -> tuple[float, float, float]:
    """(value, rate, acceleration) of one channel's reference at t [s]."""
    kind = ref[0]
    if kind == REF_STEP:  # value, start, initial
        return (ref[1] if t >= ref[2] else ref[3], 0.0, 0.0)
    if kind == REF_SINE:  # amplitude, omega, phase, offset
        arg = ref[2] * t + ref[3]
        s, c = math.sin(arg), math.cos(arg)
        a, w = ref[1], ref[2]
        return (a * s + ref[4], a * w * c, -a * w * w * s)
    if kind == REF_RAMP:  # slope, start, offset
        if t < ref[2]:
            return (ref[3], 0.0, 0.0)
        return (ref[3] + ref[1] * (t - ref[2]), ref[1], 0.0)
    return (ref[1], 0.0, 0.0)


@njit(cache=True)
def disturbance(
    pushes: np.ndarray, draws: np.ndarray, t: float
) -> tuple[float, float, float, float]:
    """(tau_x, tau_y, tau_z [N m], f_z [N]) summed over the pushes in file order; `draws` is
    this step's row of standard normal draws, one per noise push."""
    t0 = t1 = t2 = t3 = 0.0
    active = False
    for j in range(pushes.shape[0]):
        p = pushes[j]
        kind = p[P_KIND]
        if kind == PUSH_NONE:
            continue
        if not p[P_START] <= t < p[P_END]:
            continue
        if kind == PUSH_NOISE:
            value = p[P_STD] * draws[int(p[P_NOISE])]
        elif kind == PUSH_SINE:
            value = p[P_AMP] * math.sin(p[P_OMEGA] * (t - p[P_START]) + p[P_PHASE])
        else:
            value = p[P_MAG]
        ch = int(p[P_CHANNEL])
        if ch == 0:
            t0 += value
        elif ch == 1:
            t1 += value
        elif ch == 2:
            t2 += value
        else:
            t3 += value
        active = True
    if not active:
        return (0.0, 0.0, 0.0, 0.0)
    return (t0, t1, t2, t3)


@njit(cache=True)
def mix_clip(
    mix: np.ndarray, u1: float, u2: float, u3: float, u4: float
) -> tuple[float, float, float, float, bool]:
    """Eq. 11 in closed form, clamped to [0, w_max^2] when the limits are on: (w1^2 .. w4^2
    [rad^2/s^2], whether any rotor saturated)."""
    a, b, c = u1 * mix[0], mix[1], u4 * mix[2]
    r1 = a - u2 * b + c * mix[3]
    r2 = a - u3 * b + c * mix[4]
    r3 = a + u2 * b + c * mix[5]
    r4 = a + u3 * b + c * mix[6]
    if mix[8] == 0.0:
        return (r1, r2, r3, r4, False)
    hi = mix[7]
    w1 = hi if r1 > hi else (0.0 if r1 < 0.0 else r1)
    w2 = hi if r2 > hi else (0.0 if r2 < 0.0 else r2)
    w3 = hi if r3 > hi else (0.0 if r3 < 0.0 else r3)
    w4 = hi if r4 > hi else (0.0 if r4 < 0.0 else r4)
    sat = (r1 - w1 != 0.0) or (r2 - w2 != 0.0) or (r3 - w3 != 0.0) or (r4 - w4 != 0.0)
    return (w1, w2, w3, w4, sat)


@njit(cache=True)
def input_gains(model: np.ndarray, phi: float, theta: float) -> tuple[float, float, float, float]:
    """g_i of Eq. 14: b1, b2, b3 and max(cos(phi)cos(theta), 0.1)/m."""
    cz = math.cos(phi) * math.cos(theta)
    return (model[B1], model[B2], model[B3], max(cz, 0.1) / model[MASS])


@njit(cache=True)
def pid_law(
    gains: np.ndarray,
    model: np.ndarray,
    integral: np.ndarray,
    dt: float,
    x: tuple[float, float, float, float],
    dx: tuple[float, float, float, float],
    xd: tuple[float, float, float, float],
    dxd: tuple[float, float, float, float],
    ddxd: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """The PID baseline's (u1, u2, u3, u4), updating the four integrals in place."""
    g0, g1, g2, g3 = input_gains(model, x[0], x[1])
    e0, e1 = x[0] - xd[0], x[1] - xd[1]
    e2, e3 = x[2] - xd[2], x[3] - xd[3]
    de0, de1 = dx[0] - dxd[0], dx[1] - dxd[1]
    de2, de3 = dx[2] - dxd[2], dx[3] - dxd[3]
    i0 = integral[0] + e0 * dt
    i1 = integral[1] + e1 * dt
    i2 = integral[2] + e2 * dt
    i3 = integral[3] + e3 * dt
    integral[0], integral[1], integral[2], integral[3] = i0, i1, i2, i3
    kp, ki, kd = gains[0:4], gains[4:8], gains[8:12]
    u_phi = (ddxd[0] - kp[0] * e0 - ki[0] * i0 - kd[0] * de0) / g0
    u_theta = (ddxd[1] - kp[1] * e1 - ki[1] * i1 - kd[1] * de1) / g1
    u_psi = (ddxd[2] - kp[2] * e2 - ki[2] * i2 - kd[2] * de2) / g2
    u_z = (ddxd[3] - kp[3] * e3 - ki[3] * i3 - kd[3] * de3 + model[GRAVITY]) / g3
    return (u_z, u_phi, u_theta, u_psi)


@njit(cache=True)
def smc_law(
    gains: np.ndarray,
    model: np.ndarray,
    x: tuple[float, float, float, float],
    dx: tuple[float, float, float, float],
    speeds: tuple[float, float, float, float],
    xd: tuple[float, float, float, float],
    dxd: tuple[float, float, float, float],
    ddxd: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """The SMC baseline's (u1, u2, u3, u4): Eq. 22 with the nominal drift of Eq. 14."""
    g = input_gains(model, x[0], x[1])
    if gains[13] != 0.0:
        x2, x4, x6, x8 = dx[0], dx[1], dx[2], dx[3]
        xi = speeds[0] - speeds[1] + speeds[2] - speeds[3]  # Xi-bar, Eq. 9
        f = (
            model[F1] * x4 * x6 + model[F2] * x2 * x2 + model[F3] * xi * x4,
            model[F4] * x2 * x6 + model[F5] * x4 * x4 + model[F6] * xi * x2,
            model[F7] * x2 * x4 + model[F8] * x6 * x6,
            model[F9] * x8 - model[GRAVITY],
        )
    else:
        f = (0.0, 0.0, 0.0, 0.0)
    kind = int(gains[12])
    u0 = u1 = u2 = u3 = 0.0
    for i in range(4):
        e = x[i] - xd[i]
        de = dx[i] - dxd[i]
        c = gains[i]
        s = c * e + de
        sw = switching(kind, s, gains[8 + i])
        u = (-c * de - f[i] + ddxd[i] - gains[4 + i] * sw) / g[i]
        if i == 0:
            u0 = u
        elif i == 1:
            u1 = u
        elif i == 2:
            u2 = u
        else:
            u3 = u
    return (u3, u0, u1, u2)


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
    """btsmc/health.py check_state's test: finite and within the runaway bounds."""
    total = phi + theta + psi + dphi + dtheta + dpsi + z + dz
    return (
        math.isfinite(total)
        and -MAX_RATE_RAD_S < dphi < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < dtheta < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < dpsi < MAX_RATE_RAD_S
        and -MAX_POSITION_M < z < MAX_POSITION_M
        and -MAX_SPEED_M_S < dz < MAX_SPEED_M_S
        and -MAX_YAW_RAD < psi < MAX_YAW_RAD
    )


@njit(cache=True)
def metrics_add(
    acc: np.ndarray,
    plan: np.ndarray,
    t: float,
    x: tuple[float, float, float, float],
    r: tuple[float, float, float, float],
    u: tuple[float, float, float, float],
    saturated: bool,
) -> None:
    """RunMetrics.add on the accumulator row `acc`, with the step plan `plan` (4, STEP_COLS)."""
    for i in range(4):
        e = abs(x[i] - r[i])
        acc[M_SUM_SQ + i] += e * e
        if e > acc[M_MAX + i]:
            acc[M_MAX + i] = e
        acc[M_LAST + i] = e
    if acc[M_HAS_PREV] == 0.0:
        acc[M_T_FIRST] = t
    else:
        h = t - acc[M_T_PREV]
        p1, p2, p3, p4 = (
            acc[M_U_PREV],
            acc[M_U_PREV + 1],
            acc[M_U_PREV + 2],
            acc[M_U_PREV + 3],
        )
        c1, c2, c3, c4 = u
        acc[M_EFFORT] += p2 * p2 * h
        acc[M_EFFORT + 1] += p3 * p3 * h
        acc[M_EFFORT + 2] += p4 * p4 * h
        acc[M_EFFORT + 3] += p1 * p1 * h
        acc[M_VAR] += abs(c2 - p2)
        acc[M_VAR + 1] += abs(c3 - p3)
        acc[M_VAR + 2] += abs(c4 - p4)
        acc[M_VAR + 3] += abs(c1 - p1)
    for i in range(4):
        row = plan[i]
        if row[0] == 0.0 or t < row[4]:
            continue
        xi = x[i]
        excess = (xi - row[1]) * row[2]
        if excess > acc[M_EXCESS + i]:
            acc[M_EXCESS + i] = excess
        outside = abs(xi - row[1]) > row[3]
        if outside:
            acc[M_LAST_OUT + i] = t
        acc[M_OUT_NOW + i] = 1.0 if outside else 0.0
    if saturated:
        acc[M_SATURATED] += 1.0
    acc[M_U_PREV], acc[M_U_PREV + 1], acc[M_U_PREV + 2], acc[M_U_PREV + 3] = u
    acc[M_HAS_PREV] = 1.0
    acc[M_T_PREV] = t
    acc[M_COUNT] += 1.0
