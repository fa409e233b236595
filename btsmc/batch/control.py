"""One case's control step, compiled with numba: the controller, the mixer under the rotor
limits (both allocation rules), the anti-windup that follows a saturated step and the flight
envelope (the rotors' lag is btsmc/plants/rotors.py's, called by btsmc/batch/step.py).

Each function is the scalar arithmetic of its interpreted original, written in the same order
(so that the batch's numbers equal the per-case loop's bit for bit):

  mix          btsmc/mixer.py Mixer.__call__ (`clip` and `priority`, docs/allocation.md)
  prioritise   btsmc/mixer.py Mixer._prioritise
  realised     btsmc/mixer.py MixerOutput.realised_u (Eq. 10 of the applied w_i^2)
  given_up     btsmc/controllers/base.py given_up
  pid_unwind   btsmc/controllers/pid.py PIDController.realised (conditional integration)
  command      btsmc/loop.py's control step: controller -> mixer -> the realised u back to the
               controller when the mixer gave something up (BTSMC: btsmc_law.btsmc_unwind)
  inside       btsmc/envelope.py Envelope.check's test (a case outside is re-run per case,
               which gives the exact `lost` message)

Python's max(x, y) and min(x, y) are written out as the comparisons they make (the first
argument unless the second is strictly larger/smaller), so that signed zeros come out alike.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from btsmc.batch.laws import M_COUNT, input_gains, metrics_add, pid_law, reference, smc_law
from btsmc.controllers.base import GIVEN_UP_TOLERANCE
from btsmc.controllers.btsmc_law import btsmc_law, btsmc_unwind

CTRL_PID, CTRL_SMC, CTRL_BTSMC = 0, 1, 2

# the mixer: mix[:] = 1/(4 K_P), 1/(2 K_P), 1/(4 C_d), s1..s4, w_max^2, limits (1.0 on),
# K_P, C_d, priority (1.0: `priority`, 0.0: `clip`), sigma (the layout's yaw sign s1)
MX_A, MX_B, MX_C, MX_S, MX_HI, MX_LIMITS, MX_KP, MX_CD, MX_PRIORITY, MX_SIGMA = (
    0,
    1,
    2,
    3,
    7,
    8,
    9,
    10,
    11,
    12,
)
MIX_COLS = 13

# the flight envelope: env[:] = cos(tilt) (-inf: off), attitude error [rad], z error [m],
# vertical speed [m/s], body rate [rad/s] (inf: off)
ENV_COLS = 5

# PID's memory: integral[:] = the four integrals, then e dt of the last step per channel
PID_COLS = 8


@njit(cache=True)
def prioritise(
    mix: np.ndarray, t: float, r: float, p: float, y: float
) -> tuple[float, float, float, float]:
    """Mixer._prioritise on Eq. 11's parts [rad^2/s^2] (docs/allocation.md)."""
    hi = mix[MX_HI]
    half = 0.5 * hi
    r = half if r > half else (-half if r < -half else r)
    p = half if p > half else (-half if p < -half else p)
    ar, ap = abs(r), abs(p)
    y_max = 0.5 * (hi - ar - ap)
    y = y_max if y > y_max else (-y_max if y < -y_max else y)
    sy = mix[MX_SIGMA] * y
    lo1, lo2 = ar - sy, ap + sy
    lo = lo2 if lo2 > lo1 else lo1  # max(lo1, lo2)
    top1, top2 = hi - ar - sy, hi - ap + sy
    top = top2 if top2 < top1 else top1  # min(top1, top2)
    if lo > top:  # an empty interval, only by rounding
        lo = top = 0.5 * (lo + top)
    t = top if t > top else (lo if t < lo else t)
    return (t - r + sy, t - p - sy, t + r + sy, t + p - sy)


@njit(cache=True)
def mix(
    mx: np.ndarray, u1: float, u2: float, u3: float, u4: float
) -> tuple[float, float, float, float, bool]:
    """Mixer.__call__: (w1^2 .. w4^2 [rad^2/s^2], whether any rotor saturated)."""
    a, b, c = u1 * mx[MX_A], mx[MX_B], u4 * mx[MX_C]
    s0, s1, s2, s3 = mx[MX_S], mx[MX_S + 1], mx[MX_S + 2], mx[MX_S + 3]
    r1 = a - u2 * b + c * s0
    r2 = a - u3 * b + c * s1
    r3 = a + u2 * b + c * s2
    r4 = a + u3 * b + c * s3
    hi = mx[MX_HI]
    if mx[MX_LIMITS] == 0.0 or (
        not (r1 < 0.0 or r1 > hi or r2 < 0.0 or r2 > hi)
        and not (r3 < 0.0 or r3 > hi or r4 < 0.0 or r4 > hi)
    ):
        return (r1, r2, r3, r4, False)
    if mx[MX_PRIORITY] != 0.0:
        w1, w2, w3, w4 = prioritise(mx, u1 * mx[MX_A], u2 * b, u3 * b, u4 * mx[MX_C])
    else:
        w1, w2, w3, w4 = r1, r2, r3, r4
    w1 = hi if w1 > hi else (0.0 if w1 < 0.0 else w1)
    w2 = hi if w2 > hi else (0.0 if w2 < 0.0 else w2)
    w3 = hi if w3 > hi else (0.0 if w3 < 0.0 else w3)
    w4 = hi if w4 > hi else (0.0 if w4 < 0.0 else w4)
    sat = (r1 - w1 != 0.0) or (r2 - w2 != 0.0) or (r3 - w3 != 0.0) or (r4 - w4 != 0.0)
    return (w1, w2, w3, w4, sat)


@njit(cache=True)
def realised(
    mx: np.ndarray, w1: float, w2: float, w3: float, w4: float
) -> tuple[float, float, float, float]:
    """Eq. 10: the (u1..u4) that the applied w_i^2 produce (MixerOutput.realised_u)."""
    kp, cd = mx[MX_KP], mx[MX_CD]
    s0, s1, s2, s3 = mx[MX_S], mx[MX_S + 1], mx[MX_S + 2], mx[MX_S + 3]
    return (
        kp * (w1 + w2 + w3 + w4),
        kp * (w3 - w1),
        kp * (w4 - w2),
        cd * (s0 * w1 + s1 * w2 + s2 * w3 + s3 * w4),
    )


@njit(cache=True)
def given_up(requested: float, got: float) -> float:
    """requested - realised, or 0.0 when that is rounding (controllers/base.py given_up)."""
    d = requested - got
    a = abs(requested)
    scale = a if a > 1.0 else 1.0  # max(1.0, |requested|)
    return d if abs(d) > GIVEN_UP_TOLERANCE * scale else 0.0


@njit(cache=True)
def pid_unwind(
    gains: np.ndarray,
    integral: np.ndarray,
    req: tuple[float, float, float, float],
    got: tuple[float, float, float, float],
) -> None:
    """PIDController.realised: channel i (input u_(j+1)) takes back its last integral step
    when that step pushed u_i further past what the rotors gave."""
    for i in range(4):
        j = (i + 1) % 4
        d = given_up(req[j], got[j])
        step = integral[4 + i]
        if d != 0.0 and -gains[4 + i] * step * d > 0.0:
            integral[i] -= step


@njit(cache=True)
def command(
    ctype: int,
    t: float,
    control_dt: float,
    xs: tuple[float, float, float, float],
    dxs: tuple[float, float, float, float],
    speeds: tuple[float, float, float, float],
    xd: tuple[float, float, float, float],
    dxd: tuple[float, float, float, float],
    ddxd: tuple[float, float, float, float],
    mx: np.ndarray,
    model: np.ndarray,
    gains: np.ndarray,
    bt_params: np.ndarray,
    bt_memory: np.ndarray,
    integral: np.ndarray,
    wsq: np.ndarray,
) -> tuple[tuple[float, float, float, float], bool]:
    """One control step of one case: the controller's u, the mixer's w_i^2 into `wsq`, and the
    anti-windup when the mixer gave something up; returns (u, any rotor saturated)."""
    if ctype == CTRL_BTSMC:
        g = input_gains(model, xs[0], xs[1])
        u = btsmc_law(t, xs, dxs, xd, dxd, ddxd, g, bt_params, bt_memory)
    elif ctype == CTRL_SMC:
        u = smc_law(gains, model, xs, dxs, speeds, xd, dxd, ddxd)
    else:
        u = pid_law(gains, model, integral, control_dt, xs, dxs, xd, dxd, ddxd)
    w1, w2, w3, w4, sat = mix(mx, u[0], u[1], u[2], u[3])
    wsq[0], wsq[1], wsq[2], wsq[3] = w1, w2, w3, w4
    if sat and ctype != CTRL_SMC:  # SMC has no integrating state (Controller.realised)
        got = realised(mx, w1, w2, w3, w4)
        if ctype == CTRL_BTSMC:
            g = input_gains(model, xs[0], xs[1])
            lost = (
                given_up(u[1], got[1]),
                given_up(u[2], got[2]),
                given_up(u[3], got[3]),
                given_up(u[0], got[0]),
            )
            btsmc_unwind(t, lost, g, bt_params, bt_memory)
        else:
            pid_unwind(gains, integral, u, got)
    return u, sat


@njit(cache=True)
def inside(
    env: np.ndarray,
    xs: tuple[float, float, float, float],
    dz: float,
    pqr: tuple[float, float, float],
    xd: tuple[float, float, float, float],
) -> bool:
    """Envelope.check's test: True inside the flight envelope."""
    att = env[1]
    rate = env[4]
    return (
        math.cos(xs[0]) * math.cos(xs[1]) >= env[0]
        and abs(xs[0] - xd[0]) <= att
        and abs(xs[1] - xd[1]) <= att
        and abs(xs[2] - xd[2]) <= att
        and abs(xs[3] - xd[3]) <= env[2]
        and abs(dz) <= env[3]
        and abs(pqr[0]) <= rate
        and abs(pqr[1]) <= rate
        and abs(pqr[2]) <= rate
    )


@njit(cache=True)
def control_step(
    c: int,
    t: float,
    xs: tuple[float, float, float, float],
    dxs: tuple[float, float, float, float],
    sp: tuple[float, float, float, float],
    z_rate: float,
    pqr: tuple[float, float, float],
    ctype: int,
    control_dt: float,
    refs: np.ndarray,
    mix: np.ndarray,
    model: np.ndarray,
    gains: np.ndarray,
    bt_params: np.ndarray,
    bt_memory: np.ndarray,
    integral: np.ndarray,
    wsq: np.ndarray,
    acc: np.ndarray,
    plan: np.ndarray,
    env: np.ndarray,
    keep: bool,
    log_sub: int,
    kept_t: np.ndarray,
    kept_x: np.ndarray,
    kept_ref: np.ndarray,
    kept_u: np.ndarray,
) -> bool:
    """One control step of case `c` at time t [s], for both plants' kernels, in the loop's order
    (btsmc/loop.py): the references, the command (controller, mixer into `wsq`, anti-windup),
    the metrics, the kept sample, then the flight envelope. False: the vehicle is lost."""
    r0 = reference(refs[c, 0], t)
    r1 = reference(refs[c, 1], t)
    r2 = reference(refs[c, 2], t)
    r3 = reference(refs[c, 3], t)
    xd = (r0[0], r1[0], r2[0], r3[0])
    dxd = (r0[1], r1[1], r2[1], r3[1])
    ddxd = (r0[2], r1[2], r2[2], r3[2])
    u, sat = command(
        ctype,
        t,
        control_dt,
        xs,
        dxs,
        sp,
        xd,
        dxd,
        ddxd,
        mix[c],
        model[c],
        gains[c],
        bt_params[c],
        bt_memory[c],
        integral[c],
        wsq,
    )
    k = int(acc[c, M_COUNT])
    metrics_add(acc[c], plan[c], t, xs, xd, u, sat)
    if keep and k % log_sub == 0:
        j = k // log_sub
        kept_t[c, j] = t
        for i in range(4):
            kept_x[c, j, i] = xs[i]
            kept_ref[c, j, i] = xd[i]
            kept_u[c, j, i] = u[i]
    return inside(env[c], xs, z_rate, pqr, xd)
