"""The closed loop around `mujoco.batch.Batch`, compiled: what runs between two batch steps.

`between` reads each running case's state from the batch's live qpos/qvel rows as
btsmc/plants/mujoco_plant.py `_read` does (btsmc/rotations.py `euler_state`: Euler angles from
the quaternion, psi unwrapped, Euler rates from the body rates), checks its health, and, for the
next physics step n, runs the disturbance (btsmc/batch/step.py), the control step (btsmc/batch/control.py) and the rotor lag, then
writes the rotor and spin-servo controls and the drag and disturbance forces with
btsmc/plants/mujoco_io.py `write_inputs`, the very source MujocoPlant.step runs.

It runs on the calling thread, once per physics step: a few microseconds per hundred cases,
against the batch's own threads stepping the physics. A parallel loop here would hand work to
numba's threads twice per step, and on a busy machine each hand-off can wait a scheduler slice.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from btsmc.batch.control import ControlLaw, ControlRecord, controlled
from btsmc.batch.inputs import (
    STATUS_FAILED,
    STATUS_LOST,
    STATUS_RUNNING,
    MujocoCases,
    Outcome,
    Rotors,
    Timing,
    WindCases,
)
from btsmc.batch.laws import healthy
from btsmc.batch.sensing import SensingCases, seen_channels
from btsmc.batch.step import acting, disturbed, pushed
from btsmc.plants.mujoco_io import write_inputs
from btsmc.rotations import euler_state
from btsmc.sensing.step import sense_step
from btsmc.wind.field import WIND_DRAWS, wind_advance, wind_at

# the read state per case: read[:]
R_PHI, R_THETA, R_PSI, R_DPHI, R_DTHETA, R_DPSI, R_Z, R_DZ = range(8)
R_VX, R_VY, R_VZ, R_P, R_Q, R_R = range(8, 14)
R_SPEED = 14  # 4 rotor speeds [rad/s]
R_X, R_Y = 18, 19  # the horizontal position [m]
READ_COLS = 20

# the model's layout: layout[:] = qpos0, dof0, spin dofs (4), spin directions (4)
LAYOUT_COLS = 10


@njit(cache=True)
def read_state(qpos: np.ndarray, qvel: np.ndarray, lay: np.ndarray, rd: np.ndarray) -> None:
    """MujocoPlant._read of one case into `rd` (R_*); rd[R_PSI] holds the previous psi for the
    unwrap. qpos, qvel: the case's rows; lay: MujocoCases.layout."""
    q0, v0 = int(lay[0]), int(lay[1])
    p, q, r = qvel[v0 + 3], qvel[v0 + 4], qvel[v0 + 5]
    qw, qx, qy, qz = qpos[q0 + 3], qpos[q0 + 4], qpos[q0 + 5], qpos[q0 + 6]
    att = euler_state(qx, qy, qz, qw, p, q, r, rd[R_PSI])
    for i in range(6):
        rd[R_PHI + i] = att[i]
    rd[R_Z], rd[R_DZ] = qpos[q0 + 2], qvel[v0 + 2]
    rd[R_X], rd[R_Y] = qpos[q0], qpos[q0 + 1]
    rd[R_VX], rd[R_VY], rd[R_VZ] = qvel[v0], qvel[v0 + 1], qvel[v0 + 2]
    rd[R_P], rd[R_Q], rd[R_R] = p, q, r
    for i in range(4):
        rd[R_SPEED + i] = abs(qvel[int(lay[2 + i])])


@njit(cache=True)
def between(
    n: int,
    check: bool,
    setup: bool,
    timing: Timing,
    plant: MujocoCases,
    rotors: Rotors,
    law: ControlLaw,
    record: ControlRecord,
    pushes: np.ndarray,
    draws: np.ndarray,
    draw_row: int,
    wind: WindCases,
    wind_draws: np.ndarray,
    wind_row: int,
    outcome: Outcome,
    sensing: SensingCases,
) -> int:
    """Read the state (after step n - 1 when `check`: a MuJoCo warning or a failed health
    check stops the case), then (when `setup`) set up step n of every running case.

    n: the physics step to set up (t = n timing.dt).
    check: whether step n - 1 was taken (its warnings and health are checked).
    setup: whether to set up step n (False after the last step).
    timing: the block's clock (inputs.Timing).
    plant: the batch's rows and the model's layout (inputs.MujocoCases), ctrl, qfrc and the
        read state in place.
    rotors: the lag, acting and commanded w_i^2 (inputs.Rotors), in place.
    law: the controller, its constants and memory rows (control.ControlLaw), memory in place.
    record: the metrics' accumulators and the kept samples (control.ControlRecord), in place.
    pushes: (cases, pushes, PUSH_COLS) the disturbances (btsmc/signals.py push rows).
    draws: (cases, rows, noise pushes) float64 standard normal draws; draws[:, draw_row] are
        step n's.
    wind: the cases' wind (inputs.WindCases), the filters in place; wind_draws: (cases, rows,
        WIND_DRAWS) the turbulence's draws, wind_draws[:, wind_row] step n's.
    outcome: status and steps done per case (inputs.Outcome), in place.
    sensing: the block's sensors and estimators (btsmc/batch/sensing.py), in place; their
        draws[:, n % BLOCK_ROWS] are step n's.
    Returns how many cases are still running.
    """
    status, steps = outcome.status, outcome.steps
    lay = plant.layout
    q0, dof0 = int(lay[0]), int(lay[1])
    spin = (lay[6], lay[7], lay[8], lay[9])
    warning = plant.warning
    running = 0
    for c in range(plant.qpos.shape[0]):
        if status[c] != STATUS_RUNNING:
            continue
        r = plant.read[c]
        read_state(plant.qpos[c], plant.qvel[c], lay, r)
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
        t = n * timing.dt
        dist = pushed(disturbed(pushes[c]), pushes[c], draws[c, draw_row], t)
        pqr = (r[R_P], r[R_Q], r[R_R])
        row = 0
        if sensing.on:  # the sensors and estimator, every physics step (btsmc/loop.py)
            qp = plant.qpos[c]
            vb = sensing.v_before[c]
            velocity = (r[R_VX], r[R_VY], r[R_VZ])
            row = sense_step(
                n, sensing.plan[c], (qp[q0 + 4], qp[q0 + 5], qp[q0 + 6], qp[q0 + 3]), pqr,
                velocity, (vb[0], vb[1], vb[2]), (qp[q0], qp[q0 + 1], qp[q0 + 2]), r[R_PSI],
                sensing.draws[c, n % sensing.draws.shape[1]], sensing.bias[c], sensing.held[c],
                sensing.ring[c], sensing.filt[c],
            )  # fmt: skip
            vb[0], vb[1], vb[2] = velocity
        if n % timing.sub == 0:
            xs = (r[R_PHI], r[R_THETA], r[R_PSI], r[R_Z])
            dxs = (r[R_DPHI], r[R_DTHETA], r[R_DPSI], r[R_DZ])
            sp = (r[R_SPEED], r[R_SPEED + 1], r[R_SPEED + 2], r[R_SPEED + 3])
            pos = (r[R_X], r[R_Y], r[R_Z])
            vel = (r[R_VX], r[R_VY], r[R_VZ])
            cmd = rotors.command[c]
            sx, sdx = seen_channels(sensing, c, row, xs, dxs)
            if not controlled(
                law.ctype, c, t, xs, dxs, sx, sdx, sp, pqr, cmd, law, record, pos, vel
            )[1]:
                status[c] = STATUS_LOST
                running -= 1
                continue
        air = (0.0, 0.0, 0.0)
        if wind.windy[c] != 0:
            wf = wind.filters[c]
            filters = (wf[0], wf[1], wf[2], wf[3], wf[4])
            air = wind_at(wind.rows[c], wind.gusts[c], filters, t)
            filters = wind_advance(wind.rows[c], filters, wind_draws[c, wind_row])
            for j in range(WIND_DRAWS):
                wf[j] = filters[j]
        kd = plant.drag[c]
        write_inputs(
            plant.ctrl[c], plant.qfrc[c], dof0, spin, acting(rotors.lag[c], rotors.acting[c], rotors.command[c]), (kd[0], kd[1], kd[2]),
            (kd[3], kd[4], kd[5]), (r[R_VX], r[R_VY], r[R_VZ]), pqr, (dist[0], dist[1], dist[2]),
            dist[3], air,
        )  # fmt: skip
    return running
