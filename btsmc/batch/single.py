"""One run compiled whole, every logged sample kept: the kernels of the `compiled` engine of a
single run (btsmc/single/, docs/engines.md).

`fly_mujoco` and `fly_analytic` run physics steps [n0, n1) of one case in the order of
btsmc/loop.py `run`: per step n at t = n dt, the disturbance (btsmc/batch/step.py), the wind
(btsmc/wind/field.py `wind_at`, `wind_advance`) and the sensors and estimator
(btsmc/sensing/step.py `sense_step`) when the run has them, the control step every control
period (btsmc/batch/control.py `controlled`: references or the position loop, the estimate
through btsmc/batch/sensing.py `seen_channels`, controller, mixer, anti-windup, metrics, flight
envelope), the rotors' lag, the plant's step (the wind on the drag) and its health check.
Every log_sub-th control step they write one row of `rows` (the SAMPLE_* columns below, then
the feature columns EXTRA_* of the features the run flies): what the per-case loop hands its
recorders in a `Sample`, less what Python computes from it exactly (the reference of t, the
mixer's output of u). The laws are the domain modules' own, as in the
batch kernels (btsmc/batch/laws.py); MuJoCo is stepped by calling libmujoco's `mj_step` on the
run's own MjModel and MjData (`call_mj_step`), so no Python runs between two steps.

A call returns (the next step, the rows written, a STOP_* code): STOP_END when it reached n1,
STOP_LOST when the vehicle left the flight envelope at step n (its control step's row is in
`last`), STOP_FAILED when the state after step n - 1 failed the health check, STOP_WARNED when
MuJoCo counted a new warning in step n - 1 (the caller reads the counters, and calls again with
`read_first` to go on).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic
from numba.np.unsafe.ndarray import to_fixed_tuple

from btsmc.batch.analytic import GYRO_PAPER
from btsmc.batch.control import ControlLaw, ControlRecord, controlled
from btsmc.batch.inputs import Rotors, Timing, WindCases
from btsmc.batch.laws import M_COUNT, healthy
from btsmc.batch.mujoco_laws import (
    R_DZ,
    R_P,
    R_PHI,
    R_PSI,
    R_Q,
    R_R,
    R_SPEED,
    R_VX,
    R_X,
    R_Y,
    R_Z,
    read_state,
)
from btsmc.batch.sensing import SensingCases, seen_channels
from btsmc.batch.step import acting, disturbed, pushed
from btsmc.plants.eq12 import BODY_CONSTANTS, ROTOR_CONSTANTS, eq12_rates, eq12_step
from btsmc.plants.mujoco_io import write_inputs
from btsmc.rotations import body_from_euler_rates, quat_from_euler
from btsmc.sensing.filters import FILTER_COLS
from btsmc.sensing.measure import MEASUREMENT_COLS
from btsmc.sensing.step import sense_step
from btsmc.wind.field import WIND_DRAWS, wind_advance, wind_at

STOP_END, STOP_FAILED, STOP_LOST, STOP_WARNED = 0, 1, 2, 3

STILL_AIR = (0.0, 0.0, 0.0)
"""the wind [m/s] of a run without `wind:`"""

# a sample row: the control step's t [s], then State's fields in order (t, phi, theta, psi
# [rad], their rates [rad/s], z [m], z' [m/s], position (3) [m], velocity (3) [m/s],
# quat_xyzw (4), body_rates (3) [rad/s], rotor_speeds (4) [rad/s]), u1..u4, the disturbance
# (tau_x, tau_y, tau_z [N m], f_z [N]), then the controller's diagnostics
SAMPLE_T = 0
SAMPLE_STATE = 1
STATE_COLS = 26
SAMPLE_U = SAMPLE_STATE + STATE_COLS
SAMPLE_DIST = SAMPLE_U + 4
SAMPLE_DIAG = SAMPLE_DIST + 4

# the feature columns, appended after the diagnostics only for a feature the run flies: the
# kernels take `extra` (EXTRA_SLOTS,) int64, the first column of each block or -1 (off)
EXTRA_AIR, EXTRA_HELD, EXTRA_SENSED = 0, 1, 2
EXTRA_SLOTS = 3
AIR_COLS = 3
"""the wind the drag sees over the step that follows the sample [m/s, world] (docs/wind.md)"""
HELD_COLS = 6
"""the position loop's held output (phi_d, theta_d [rad], their rates [rad/s], accelerations
[rad/s^2]: btsmc/batch/control.py ControlLaw.pos_held) after the control step"""
EST_COLS = 8
"""what the controller saw: (phi, theta, psi, their rates, z, z_rate), State's fields 1..8"""
SENSED_COLS = EST_COLS + MEASUREMENT_COLS + FILTER_COLS
"""with sensors: the estimate (EST_COLS), the reading it came from (the latency ring's row,
MEASUREMENT_COLS: btsmc/sensing/measure.py) and the estimator's state (FILTER_COLS)"""


class MujocoRun(NamedTuple):
    """One MjModel/MjData pair as the kernel steps it (btsmc/single/fly.py builds it from the
    run's MujocoPlant).

    step_fn, model, data: the addresses of libmujoco's mj_step, the MjModel and the MjData;
    layout: (LAYOUT_COLS,) btsmc/batch/mujoco_laws.py's layout; drag: (6,) K_fd [N s/m] then
    K_fa [N m/(rad/s)^2]; qpos, qvel, ctrl, qfrc: the MjData's arrays (ctrl, qfrc in place);
    time: (1,) MjData.time [s]; warnings: (mjNWARNING,) int32 the warning counters; seen: their
    values at the last look, in place; read: (READ_COLS,) the state read (mujoco_laws.R_*).
    """

    step_fn: int
    model: int
    data: int
    layout: np.ndarray
    drag: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    qfrc: np.ndarray
    time: np.ndarray
    warnings: np.ndarray
    seen: np.ndarray
    read: np.ndarray


class AnalyticRun(NamedTuple):
    """The analytic plant of one run (btsmc/plants/eq12.py): body (BODY_CONSTANTS,), rotor
    (ROTOR_CONSTANTS,) its constants; state (12,) the 12-state, speeds (4,) the rotor speeds
    [rad/s] and time (1,) the plant's clock [s] (AnalyticPlant's t), all three in place."""

    body: np.ndarray
    rotor: np.ndarray
    state: np.ndarray
    speeds: np.ndarray
    time: np.ndarray


@intrinsic
def call_mj_step(typingctx, fn, model, data):  # type: ignore[no-untyped-def]
    """mj_step(model, data) through the function's address (no Python, no GIL): addresses as
    integers, so that the compiled code holds none and numba can cache it."""
    sig = types.void(types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fn_addr, m_addr, d_addr = args
        ptr = ir.IntType(8).as_pointer()
        fn_type = ir.FunctionType(ir.VoidType(), [ptr, ptr])
        target = builder.inttoptr(fn_addr, fn_type.as_pointer())
        builder.call(target, [builder.inttoptr(m_addr, ptr), builder.inttoptr(d_addr, ptr)])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def _wanted(record: ControlRecord, ok: bool) -> bool:
    """Whether the control step just taken gives a row: a logged one, or the one that lost the
    vehicle (the caller then writes the State's columns into its `state` row first)."""
    return not ok or (int(record.acc[0, M_COUNT]) - 1) % record.log_sub == 0


@njit(cache=True)
def _keep(
    rows: np.ndarray,
    kept: int,
    last: np.ndarray,
    record: ControlRecord,
    ok: bool,
    t: float,
    state: np.ndarray,
    u: tuple,
    dist: tuple,
    diag: np.ndarray,
    featured: bool,
    extra: np.ndarray,
    air: tuple,
    law: ControlLaw,
    sensing: SensingCases,
    ring_row: int,
    sx: tuple,
    sdx: tuple,
) -> int:
    """The control step's row at t [s] into rows[kept] when it is logged, and into `last` when
    it lost the vehicle (not ok); returns the rows kept. state: (STATE_COLS,) its State;
    featured: the run flies a feature with columns of its own (`_keep_extra` writes them, from
    extra, air, law, sensing, ring_row, sx and sdx)."""
    logged = (int(record.acc[0, M_COUNT]) - 1) % record.log_sub == 0
    for target in range(2):
        if (target == 0 and not logged) or (target == 1 and ok):
            continue
        row = rows[kept] if target == 0 else last
        row[SAMPLE_T] = t
        for i in range(STATE_COLS):
            row[SAMPLE_STATE + i] = state[i]
        for i in range(4):
            row[SAMPLE_U + i] = u[i]
            row[SAMPLE_DIST + i] = dist[i]
        for i in range(diag.shape[0]):
            row[SAMPLE_DIAG + i] = diag[i]
        if featured:
            _keep_extra(row, extra, air, law, sensing, ring_row, sx, sdx)
    return kept + 1 if logged else kept


@njit(cache=True)
def _keep_extra(
    row: np.ndarray,
    extra: np.ndarray,
    air: tuple,
    law: ControlLaw,
    sensing: SensingCases,
    ring_row: int,
    sx: tuple,
    sdx: tuple,
) -> None:
    """The feature columns of a row just kept (`extra` says which, btsmc/single/extras.py
    reads them): the wind `air` [m/s], the position loop's held output, and with sensors the
    estimate (sx, sdx: what `seen_channels` gave), the ring's row `ring_row` and the filter."""
    c = extra[EXTRA_AIR]
    if c >= 0:
        for i in range(AIR_COLS):
            row[c + i] = air[i]
    c = extra[EXTRA_HELD]
    if c >= 0:
        for i in range(HELD_COLS):
            row[c + i] = law.pos_held[0, i]
    c = extra[EXTRA_SENSED]
    if c >= 0:
        for i in range(3):
            row[c + i] = sx[i]
            row[c + 3 + i] = sdx[i]
        row[c + 6], row[c + 7] = sx[3], sdx[3]
        c += EST_COLS
        for i in range(MEASUREMENT_COLS):
            row[c + i] = sensing.ring[0, ring_row, i]
        c += MEASUREMENT_COLS
        for i in range(FILTER_COLS):
            row[c + i] = sensing.filt[0, i]


@njit(cache=True)
def _state_mujoco(row: np.ndarray, mj: MujocoRun) -> None:
    """The State MujocoPlant._read gives, from the read state and the MjData's arrays, into
    the (STATE_COLS,) `row`."""
    r = mj.read
    q0 = int(mj.layout[0])
    s = 0
    row[s] = mj.time[0]
    for i in range(6):
        row[s + 1 + i] = r[R_PHI + i]
    row[s + 7], row[s + 8] = r[R_Z], r[R_DZ]
    row[s + 9], row[s + 10], row[s + 11] = mj.qpos[q0], mj.qpos[q0 + 1], mj.qpos[q0 + 2]
    row[s + 12], row[s + 13], row[s + 14] = r[R_VX], r[R_VX + 1], r[R_VX + 2]
    qpos = mj.qpos
    row[s + 15], row[s + 16] = qpos[q0 + 4], qpos[q0 + 5]
    row[s + 17], row[s + 18] = qpos[q0 + 6], qpos[q0 + 3]
    row[s + 19], row[s + 20], row[s + 21] = r[R_P], r[R_Q], r[R_R]
    for i in range(4):
        row[s + 22 + i] = r[R_SPEED + i]


@njit(cache=True)
def _new_warning(mj: MujocoRun) -> bool:
    warned = False
    for w in range(mj.warnings.shape[0]):
        if mj.warnings[w] != mj.seen[w]:
            warned = True
            mj.seen[w] = mj.warnings[w]
    return warned


@njit(cache=True, nogil=True, inline="always")
def fly_mujoco(
    ctype: int,
    n0: int,
    n1: int,
    read_first: bool,
    timing: Timing,
    mj: MujocoRun,
    rotors: Rotors,
    law: ControlLaw,
    record: ControlRecord,
    pushes: np.ndarray,
    draws: np.ndarray,
    diag: np.ndarray,
    rows: np.ndarray,
    last: np.ndarray,
    wind: WindCases,
    wind_draws: np.ndarray,
    sensing: SensingCases,
    extra: np.ndarray,
) -> tuple[int, int, int]:
    """Steps [n0, n1) of the run on MuJoCo (the module docstring says what it returns).

    ctype: the controller (law.ctype), a compile-time constant in the kernels of
    btsmc/single/kernels.py, which so compile the flown law alone; read_first: read (and,
    after a step, check) the state first: at the start and after
    STOP_WARNED. timing, rotors, law, record: as the batch kernels take them, one case (row 0);
    pushes: (1, pushes, PUSH_COLS); draws: (1, rows, noise pushes) this block's draws, row
    n % rows for step n; diag: the controller's diagnostics (a view of its memory); rows:
    (samples, cols) out; last: (cols,) out, the row of the control step that lost the vehicle;
    wind, wind_draws: the run's wind (btsmc/batch/inputs.py WindCases, one case, its filters
    in place) and this block's turbulence draws, row n % rows for step n; sensing: the run's
    sensors and estimator (btsmc/batch/sensing.py, one case, in place; their draws row
    n % rows for step n); extra: (EXTRA_SLOTS,) where the feature columns go (-1: not kept).
    """
    r = mj.read
    lay = mj.layout
    dof0 = int(lay[1])
    spin = (lay[6], lay[7], lay[8], lay[9])
    kd = mj.drag
    kfd, kfa = (kd[0], kd[1], kd[2]), (kd[3], kd[4], kd[5])
    push = pushes[0]
    on = disturbed(push)
    block = draws.shape[1]
    k, act, cmd = rotors.lag[0], rotors.acting[0], rotors.command[0]
    dt, sub = timing.dt, timing.sub
    state = np.empty(STATE_COLS)
    kept = 0
    windy = wind.windy[0] != 0
    wrow, gusts, wf = wind.rows[0], wind.gusts[0], wind.filters[0]
    wind_block = wind_draws.shape[1]
    air = STILL_AIR
    sensed = sensing.on
    vb = sensing.v_before[0]
    sense_block = sensing.draws.shape[1]
    q0 = int(lay[0])
    ring_row = 0
    featured = extra[EXTRA_AIR] >= 0 or extra[EXTRA_HELD] >= 0 or extra[EXTRA_SENSED] >= 0
    if read_first:
        read_state(mj.qpos, mj.qvel, lay, r)
        if n0 > 0 and not healthy(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]):
            return n0, kept, STOP_FAILED
    for n in range(n0, n1):
        t = n * dt
        dist = pushed(on, push, draws[0, n % block], t)
        if windy:  # the air's velocity, one value per step (btsmc/loop.py), filters in place
            filters = (wf[0], wf[1], wf[2], wf[3], wf[4])
            air = wind_at(wrow, gusts, filters, t)
            filters = wind_advance(wrow, filters, wind_draws[0, n % wind_block])
            for j in range(WIND_DRAWS):
                wf[j] = filters[j]
        pqr = (r[R_P], r[R_Q], r[R_R])
        if sensed:  # the sensors and estimator, every physics step (btsmc/loop.py)
            qp = mj.qpos
            velocity = (r[R_VX], r[R_VX + 1], r[R_VX + 2])
            ring_row = sense_step(
                n, sensing.plan[0], (qp[q0 + 4], qp[q0 + 5], qp[q0 + 6], qp[q0 + 3]), pqr,
                velocity, (vb[0], vb[1], vb[2]), (qp[q0], qp[q0 + 1], qp[q0 + 2]), r[R_PSI],
                sensing.draws[0, n % sense_block], sensing.bias[0], sensing.held[0],
                sensing.ring[0], sensing.filt[0],
            )  # fmt: skip
            vb[0], vb[1], vb[2] = velocity
        if n % sub == 0:
            xs = (r[R_PHI], r[R_PHI + 1], r[R_PSI], r[R_Z])
            dxs = (r[R_PHI + 3], r[R_PHI + 4], r[R_PHI + 5], r[R_DZ])
            sp = (r[R_SPEED], r[R_SPEED + 1], r[R_SPEED + 2], r[R_SPEED + 3])
            pos, vel = (r[R_X], r[R_Y], r[R_Z]), (r[R_VX], r[R_VX + 1], r[R_VX + 2])
            sx, sdx = seen_channels(sensing, 0, ring_row, xs, dxs)
            u, ok = controlled(ctype, 0, t, xs, dxs, sx, sdx, sp, pqr, cmd, law, record, pos, vel)
            if _wanted(record, ok):
                _state_mujoco(state, mj)
                kept = _keep(
                    rows, kept, last, record, ok, t, state, u, dist, diag, featured, extra, air,
                    law, sensing, ring_row, sx, sdx,
                )  # fmt: skip
            if not ok:
                return n, kept, STOP_LOST
        write_inputs(
            mj.ctrl, mj.qfrc, dof0, spin, acting(k, act, cmd), kfd, kfa,
            (r[R_VX], r[R_VX + 1], r[R_VX + 2]), pqr, (dist[0], dist[1], dist[2]), dist[3],
            air,
        )  # fmt: skip
        call_mj_step(mj.step_fn, mj.model, mj.data)
        if _new_warning(mj):
            return n + 1, kept, STOP_WARNED
        read_state(mj.qpos, mj.qvel, lay, r)
        if not healthy(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]):
            return n + 1, kept, STOP_FAILED
    return n1, kept, STOP_END


@njit(cache=True)
def _state_analytic(row: np.ndarray, tp: float, x: tuple, sp: tuple) -> None:
    """The State AnalyticPlant._read gives (its default options: Euler rates as body rates),
    into the (STATE_COLS,) `row`."""
    s = 0
    row[s] = tp
    for i in range(6):
        row[s + 1 + i] = x[6 + i]
    row[s + 7], row[s + 8] = x[2], x[5]
    for i in range(6):
        row[s + 9 + i] = x[i]
    q = quat_from_euler(x[6], x[7], x[8])
    w = body_from_euler_rates(x[6], x[7], x[9], x[10], x[11])
    for i in range(4):
        row[s + 15 + i] = q[i]
        row[s + 22 + i] = sp[i]
    for i in range(3):
        row[s + 19 + i] = w[i]


@njit(cache=True, nogil=True, inline="always")
def fly_analytic(
    ctype: int,
    n0: int,
    n1: int,
    timing: Timing,
    plant: AnalyticRun,
    rotors: Rotors,
    law: ControlLaw,
    record: ControlRecord,
    pushes: np.ndarray,
    draws: np.ndarray,
    diag: np.ndarray,
    rows: np.ndarray,
    last: np.ndarray,
    wind: WindCases,
    wind_draws: np.ndarray,
    sensing: SensingCases,
    extra: np.ndarray,
) -> tuple[int, int, int]:
    """Steps [n0, n1) of the run on the analytic plant (Eq. 12 with RK4, x and y included);
    the arguments as `fly_mujoco`'s."""
    dt, sub = timing.dt, timing.sub
    state = np.empty(STATE_COLS)
    body = to_fixed_tuple(plant.body, BODY_CONSTANTS)
    rotor = to_fixed_tuple(plant.rotor, ROTOR_CONSTANTS)
    x = to_fixed_tuple(plant.state, 12)
    spd = plant.speeds
    sp = (spd[0], spd[1], spd[2], spd[3])
    tp = plant.time[0]
    push = pushes[0]
    on = disturbed(push)
    block = draws.shape[1]
    k, act, cmd = rotors.lag[0], rotors.acting[0], rotors.command[0]
    kept = 0
    code = STOP_END
    end = n1
    windy = wind.windy[0] != 0
    wrow, gusts, wf = wind.rows[0], wind.gusts[0], wind.filters[0]
    filters = (wf[0], wf[1], wf[2], wf[3], wf[4])
    wind_block = wind_draws.shape[1]
    air = STILL_AIR
    sensed = sensing.on
    vb = sensing.v_before[0]
    v_before = (vb[0], vb[1], vb[2])
    sense_block = sensing.draws.shape[1]
    ring_row = 0
    featured = extra[EXTRA_AIR] >= 0 or extra[EXTRA_HELD] >= 0 or extra[EXTRA_SENSED] >= 0
    for n in range(n0, n1):
        t = n * dt
        dist = pushed(on, push, draws[0, n % block], t)
        if windy:  # the air's velocity, one value per step (btsmc/loop.py)
            air = wind_at(wrow, gusts, filters, t)
            filters = wind_advance(wrow, filters, wind_draws[0, n % wind_block])
        if sensed:  # the sensors and estimator, every physics step (btsmc/loop.py)
            velocity = (x[3], x[4], x[5])
            ring_row = sense_step(
                n, sensing.plan[0], quat_from_euler(x[6], x[7], x[8]),
                body_from_euler_rates(x[6], x[7], x[9], x[10], x[11]), velocity, v_before,
                (x[0], x[1], x[2]), x[8], sensing.draws[0, n % sense_block], sensing.bias[0],
                sensing.held[0], sensing.ring[0], sensing.filt[0],
            )  # fmt: skip
            v_before = velocity
        if n % sub == 0:
            xs = (x[6], x[7], x[8], x[2])
            dxs = (x[9], x[10], x[11], x[5])
            pqr = body_from_euler_rates(x[6], x[7], x[9], x[10], x[11])
            pos, vel = (x[0], x[1], x[2]), (x[3], x[4], x[5])
            sx, sdx = seen_channels(sensing, 0, ring_row, xs, dxs)
            u, ok = controlled(ctype, 0, t, xs, dxs, sx, sdx, sp, pqr, cmd, law, record, pos, vel)
            if _wanted(record, ok):
                _state_analytic(state, tp, x, sp)
                kept = _keep(
                    rows, kept, last, record, ok, t, state, u, dist, diag, featured, extra, air,
                    law, sensing, ring_row, sx, sdx,
                )  # fmt: skip
            if not ok:
                code, end = STOP_LOST, n
                break
        w = acting(k, act, cmd)
        torque = (dist[0], dist[1], dist[2])
        x, sp = eq12_step(
            eq12_rates, x, dt, w, torque, dist[3], air, body, rotor, GYRO_PAPER, True,
            timing.integrator,
        )  # fmt: skip
        tp += dt
        if not healthy(x[6], x[7], x[8], x[9], x[10], x[11], x[2], x[5]):
            code, end = STOP_FAILED, n + 1
            break
    for j in range(12):
        plant.state[j] = x[j]
    spd[0], spd[1], spd[2], spd[3] = sp
    plant.time[0] = tp
    if sensed:
        vb[0], vb[1], vb[2] = v_before
    for j in range(WIND_DRAWS):
        wf[j] = filters[j]
    return end, kept, code
