"""The analytic plant over a batch: Eq. 12 with RK4, the whole closed loop of a block of cases
compiled into one function (`advance`), no Python per step.

`advance` runs physics steps [n0, n1) of every case, in parallel over the cases (numba
`prange`), each case through the order of btsmc/sim.py: per step n at t = n dt, the
disturbance; every control period the reference, the controller, the mixer, the anti-windup,
the metrics (and the kept samples) and the flight envelope; then the rotors' lag and one RK4
step with the command held, and the health check. A case that fails the check or leaves the
envelope stops there with its status set (the caller re-runs it per case for the exact
message). The RK4 step and Eq. 12 are btsmc/plants/analytic.py's `step` and `derivative`
with their default options (the paper's gyroscopic sign and friction, Euler rates as body
rates), written in the same order, without the x and y rows (see `derivative`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from btsmc.batch.control import (
    CTRL_BTSMC,
    CTRL_PID,
    CTRL_SMC,
    ControlLaw,
    ControlRecord,
    control_step,
    euler_body_rates,
    lag,
)
from btsmc.batch.laws import (
    MODEL_COLS,
    disturbance,
    healthy,
)

# plant constants per case: pc[:]
PC_M, PC_JX, PC_JY, PC_JZ, PC_JR, PC_D, PC_KP, PC_CD = range(8)
PC_SG = 8  # 4 yaw signs
PC_KFD = 12  # 3 translational drag coefficients [N s/m]
PC_KFA = 15  # 3 rotational drag coefficients [N m/(rad/s)^2]
PC_G = 18
PLANT_COLS = 19

_INTEGRATED = (2, 5, 6, 7, 8, 9, 10, 11)
"""the state slots the batch integrates: z, z', phi, theta, psi and their rates"""

STATUS_RUNNING, STATUS_FAILED, STATUS_LOST = 0, 1, 2
__all__ = ["CTRL_BTSMC", "CTRL_PID", "CTRL_SMC", "advance"]

assert MODEL_COLS == 14


@njit(cache=True)
def derivative(
    pc: np.ndarray,
    x: np.ndarray,
    out: np.ndarray,
    u1: float,
    tau0: float,
    tau1: float,
    tau2: float,
    xi: float,
    dist: tuple[float, float, float, float],
) -> None:
    """Eq. 12 at the 12-state x into `out` (AnalyticPlant.derivative), but for the x and y
    rows: they feed no other row, and nothing the batch reports reads them (the controllers,
    the metrics and the health check see phi, theta, psi, z and their rates), so x, y and their
    rates stay 0 and sin(theta), cos(psi), sin(psi), which only they need, are not computed."""
    dz = x[5]
    phi, theta = x[6], x[7]
    dphi, dtheta, dpsi = x[9], x[10], x[11]
    m, jx, jy, jz, jr = pc[PC_M], pc[PC_JX], pc[PC_JY], pc[PC_JZ], pc[PC_JR]
    cphi = math.cos(phi)
    cth = math.cos(theta)
    tdx, tdy, tdz, fz = dist
    out[2] = dz
    out[5] = (-pc[PC_KFD + 2] * dz + cphi * cth * u1 + fz) / m - pc[PC_G]
    out[6] = dphi
    out[7] = dtheta
    out[8] = dpsi
    out[9] = (
        (jy - jz) * dpsi * dtheta - pc[PC_KFA] * dphi * dphi - jr * xi * dtheta + tau0 + tdx
    ) / jx
    out[10] = (
        (jz - jx) * dpsi * dphi - pc[PC_KFA + 1] * dtheta * dtheta + jr * xi * dphi + tau1 + tdy
    ) / jy
    out[11] = ((jx - jy) * dphi * dtheta - pc[PC_KFA + 2] * dpsi * dpsi + tau2 + tdz) / jz


@njit(cache=True)
def rk4_step(
    pc: np.ndarray,
    x: np.ndarray,
    work: np.ndarray,
    speeds: np.ndarray,
    w1: float,
    w2: float,
    w3: float,
    w4: float,
    dist: tuple[float, float, float, float],
    h: float,
) -> None:
    """AnalyticPlant.step: one RK4 step of x in place with the acting w_i^2 held (after the
    rotors' lag); `speeds` gets the realised rotor speeds [rad/s]; `work` is (5, 12) scratch."""
    kp, cd, d = pc[PC_KP], pc[PC_CD], pc[PC_D]
    u1 = kp * (w1 + w2 + w3 + w4)
    tau0 = d * kp * (w3 - w1)
    tau1 = d * kp * (w4 - w2)
    tau2 = cd * (pc[PC_SG] * w1 + pc[PC_SG + 1] * w2 + pc[PC_SG + 2] * w3 + pc[PC_SG + 3] * w4)
    s0 = math.sqrt(w1) if w1 > 0.0 else 0.0
    s1 = math.sqrt(w2) if w2 > 0.0 else 0.0
    s2 = math.sqrt(w3) if w3 > 0.0 else 0.0
    s3 = math.sqrt(w4) if w4 > 0.0 else 0.0
    xi = 1.0 * (s0 - s1 + s2 - s3)  # Xi-bar, Eq. 9, the paper's sign
    hh = 0.5 * h
    a, b, c, dd, tmp = work[0], work[1], work[2], work[3], work[4]
    derivative(pc, x, a, u1, tau0, tau1, tau2, xi, dist)
    for j in _INTEGRATED:
        tmp[j] = x[j] + hh * a[j]
    derivative(pc, tmp, b, u1, tau0, tau1, tau2, xi, dist)
    for j in _INTEGRATED:
        tmp[j] = x[j] + hh * b[j]
    derivative(pc, tmp, c, u1, tau0, tau1, tau2, xi, dist)
    for j in _INTEGRATED:
        tmp[j] = x[j] + h * c[j]
    derivative(pc, tmp, dd, u1, tau0, tau1, tau2, xi, dist)
    h6 = h / 6.0
    for j in _INTEGRATED:
        x[j] = x[j] + h6 * (a[j] + 2.0 * b[j] + 2.0 * c[j] + dd[j])
    speeds[0], speeds[1], speeds[2], speeds[3] = s0, s1, s2, s3


@njit(cache=True, parallel=True)
def advance(
    n0: int,
    n1: int,
    dt: float,
    control_dt: float,
    sub: int,
    log_sub: int,
    ctype: int,
    keep: bool,
    pc: np.ndarray,
    mix: np.ndarray,
    lag_k: np.ndarray,
    acting: np.ndarray,
    env: np.ndarray,
    model: np.ndarray,
    gains: np.ndarray,
    bt_params: np.ndarray,
    bt_memory: np.ndarray,
    integral: np.ndarray,
    refs: np.ndarray,
    pushes: np.ndarray,
    draws: np.ndarray,
    plan: np.ndarray,
    state: np.ndarray,
    speeds: np.ndarray,
    omega_sq: np.ndarray,
    work: np.ndarray,
    acc: np.ndarray,
    status: np.ndarray,
    steps: np.ndarray,
    kept_t: np.ndarray,
    kept_x: np.ndarray,
    kept_ref: np.ndarray,
    kept_u: np.ndarray,
) -> None:
    """Physics steps [n0, n1) of every case still running (see the module docstring).

    draws: (cases, n1 - n0, noise pushes) this stretch's standard normal draws, row n - n0 for
    step n. kept_*: (cases, samples, ...) written at every log_sub-th control sample when keep.
    """
    law = ControlLaw(
        ctype, control_dt, refs, mix, env, model, gains, bt_params, bt_memory, integral, plan
    )
    record = ControlRecord(keep, log_sub, acc, kept_t, kept_x, kept_ref, kept_u)
    for c in prange(state.shape[0]):
        if status[c] != STATUS_RUNNING:
            continue
        x = state[c]
        spd = speeds[c]
        wsq = omega_sq[c]
        disturbed = pushes.shape[1] > 0 and pushes[c, 0, 1] >= 0.0
        noisy = draws.shape[1] > 1  # else one row of zeros, never read
        for n in range(n0, n1):
            t = n * dt
            dist = (0.0, 0.0, 0.0, 0.0)
            if disturbed:
                dist = disturbance(pushes[c], draws[c, n - n0 if noisy else 0], t)
            if n % sub == 0:
                xs = (x[6], x[7], x[8], x[2])
                dxs = (x[9], x[10], x[11], x[5])
                sp = (spd[0], spd[1], spd[2], spd[3])
                pqr = euler_body_rates(x[6], x[7], x[9], x[10], x[11])
                if not control_step(c, t, xs, dxs, sp, pqr, wsq, law, record):
                    status[c] = STATUS_LOST
                    break
            w1, w2, w3, w4 = lag(lag_k[c], acting[c], wsq)
            rk4_step(pc[c], x, work[c], spd, w1, w2, w3, w4, dist, dt)
            steps[c] = n + 1
            if not healthy(x[6], x[7], x[8], x[9], x[10], x[11], x[2], x[5]):
                status[c] = STATUS_FAILED
                break
