"""The closed loop around `mujoco.batch.Batch`, compiled: what runs between two batch steps.

`between` reads each running case's state from the batch's live qpos/qvel rows as
btsmc/plants/mujoco_plant.py `_read` does (Euler angles from the quaternion, psi unwrapped,
Euler rates from the body rates), checks its health, and, for the next physics step n, computes
the disturbance, at a control step the reference, the controller, the mixer, the anti-windup,
the metrics and the flight envelope, and writes the rotor controls (after the rotors' lag), the
spin-servo controls and the drag and disturbance forces (MujocoPlant.step).

It runs on the calling thread, once per physics step: a few microseconds per hundred cases,
against the batch's own threads stepping the physics. A parallel loop here would hand work to
numba's threads twice per step, and on a busy machine each hand-off can wait a scheduler slice.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from btsmc.batch.analytic import STATUS_FAILED, STATUS_LOST, STATUS_RUNNING
from btsmc.batch.control import ControlLaw, ControlRecord, control_step, lag
from btsmc.batch.laws import disturbance, healthy

_TWO_PI = 2.0 * math.pi

# the read state per case: rd[:]
R_PHI, R_THETA, R_PSI, R_DPHI, R_DTHETA, R_DPSI, R_Z, R_DZ = range(8)
R_VX, R_VY, R_VZ, R_P, R_Q, R_R = range(8, 14)
R_SPEED = 14  # 4 rotor speeds [rad/s]
READ_COLS = 18

# the model's layout: lay[:] = qpos0, dof0, spin dofs (4), spin directions (4)
LAYOUT_COLS = 10


@njit(cache=True)
def read_state(qpos: np.ndarray, qvel: np.ndarray, lay: np.ndarray, rd: np.ndarray) -> None:
    """MujocoPlant._read into `rd`; rd[R_PSI] holds the previous psi for the unwrap."""
    q0, v0 = int(lay[0]), int(lay[1])
    pz = qpos[q0 + 2]
    qw, qx, qy, qz = qpos[q0 + 3], qpos[q0 + 4], qpos[q0 + 5], qpos[q0 + 6]
    vx, vy, vz = qvel[v0], qvel[v0 + 1], qvel[v0 + 2]
    p, q, r = qvel[v0 + 3], qvel[v0 + 4], qvel[v0 + 5]
    phi = math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    sin_theta = 2.0 * (qw * qy - qz * qx)
    theta = math.asin(1.0 if sin_theta > 1.0 else -1.0 if sin_theta < -1.0 else sin_theta)
    psi = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    psi = psi + _TWO_PI * round((rd[R_PSI] - psi) / _TWO_PI)
    sphi, cphi = math.sin(phi), math.cos(phi)
    ctheta = math.cos(theta)
    ctheta = ctheta if abs(ctheta) > 1e-9 else math.copysign(1e-9, ctheta)
    a = q * sphi + r * cphi
    rd[R_PHI], rd[R_THETA], rd[R_PSI] = phi, theta, psi
    rd[R_DPHI] = p + a * math.sin(theta) / ctheta
    rd[R_DTHETA] = q * cphi - r * sphi
    rd[R_DPSI] = a / ctheta
    rd[R_Z], rd[R_DZ] = pz, vz
    rd[R_VX], rd[R_VY], rd[R_VZ] = vx, vy, vz
    rd[R_P], rd[R_Q], rd[R_R] = p, q, r
    for i in range(4):
        rd[R_SPEED + i] = abs(qvel[int(lay[2 + i])])


@njit(cache=True)
def between(
    n: int,
    check: bool,
    setup: bool,
    dt: float,
    control_dt: float,
    sub: int,
    log_sub: int,
    ctype: int,
    keep: bool,
    lay: np.ndarray,
    drag: np.ndarray,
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
    draw_row: int,
    plan: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    ctrl: np.ndarray,
    qfrc: np.ndarray,
    warning: np.ndarray,
    rd: np.ndarray,
    omega_sq: np.ndarray,
    acc: np.ndarray,
    status: np.ndarray,
    steps: np.ndarray,
    kept_t: np.ndarray,
    kept_x: np.ndarray,
    kept_ref: np.ndarray,
    kept_u: np.ndarray,
) -> int:
    """Read the state (after step n - 1 when `check`: a MuJoCo warning or a failed health
    check stops the case), then (when `setup`) set up step n of every running case.

    drag: (cases, 6) K_fd then K_fa; draws[:, draw_row]: (cases, noise pushes) this step's
    normal draws. Returns how many cases are still running.
    """
    law = ControlLaw(
        ctype, control_dt, refs, mix, env, model, gains, bt_params, bt_memory, integral, plan
    )
    record = ControlRecord(keep, log_sub, acc, kept_t, kept_x, kept_ref, kept_u)
    running = 0
    for c in range(qpos.shape[0]):
        if status[c] != STATUS_RUNNING:
            continue
        r = rd[c]
        read_state(qpos[c], qvel[c], lay, r)
        if check:
            steps[c] = n
            warned = False
            for w in range(warning.shape[1]):
                if warning[c, w, 0] != 0:
                    warned = True
            if warned or not healthy(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]):
                status[c] = STATUS_FAILED
                continue
        running += 1
        if not setup:
            continue
        t = n * dt
        dist = (0.0, 0.0, 0.0, 0.0)
        if pushes.shape[1] > 0 and pushes[c, 0, 1] >= 0.0:
            dist = disturbance(pushes[c], draws[c, draw_row], t)
        wsq = omega_sq[c]
        if n % sub == 0:
            xs = (r[R_PHI], r[R_THETA], r[R_PSI], r[R_Z])
            dxs = (r[R_DPHI], r[R_DTHETA], r[R_DPSI], r[R_DZ])
            sp = (r[R_SPEED], r[R_SPEED + 1], r[R_SPEED + 2], r[R_SPEED + 3])
            pqr = (r[R_P], r[R_Q], r[R_R])
            if not control_step(c, t, xs, dxs, sp, pqr, wsq, law, record):
                status[c] = STATUS_LOST
                running -= 1
                continue
        w1, w2, w3, w4 = lag(lag_k[c], acting[c], wsq)
        cc = ctrl[c]
        cc[0], cc[1], cc[2], cc[3] = w1, w2, w3, w4
        cc[4] = lay[6] * math.sqrt(w1) if w1 > 0.0 else 0.0
        cc[5] = lay[7] * math.sqrt(w2) if w2 > 0.0 else 0.0
        cc[6] = lay[8] * math.sqrt(w3) if w3 > 0.0 else 0.0
        cc[7] = lay[9] * math.sqrt(w4) if w4 > 0.0 else 0.0
        f = qfrc[c]
        v0 = int(lay[1])
        kd = drag[c]
        p, q, rr = r[R_P], r[R_Q], r[R_R]
        f[v0] = -kd[0] * r[R_VX]
        f[v0 + 1] = -kd[1] * r[R_VY]
        f[v0 + 2] = -kd[2] * r[R_VZ] + dist[3]
        f[v0 + 3] = -kd[3] * p * abs(p) + dist[0]
        f[v0 + 4] = -kd[4] * q * abs(q) + dist[1]
        f[v0 + 5] = -kd[5] * rr * abs(rr) + dist[2]
    return running
