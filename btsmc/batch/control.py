"""One case's control step, compiled with numba for both plants' kernels: the references, the
controller, the mixer under the rotor limits, the anti-windup that follows a saturated step, the
metrics, the kept sample and the flight envelope, in the loop's order (btsmc/loop.py). The rotors'
lag is btsmc/plants/rotors.py's, called by btsmc/batch/step.py.

Every law here is the domain module's own function, compiled in (btsmc/batch/laws.py lists
them): `command` and `controlled` only route a case's array rows to them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from btsmc.batch.flown_law import (
    CTRL_BTSMC,
    CTRL_PID,
    CTRL_SMC,
    controller_u,
    controller_unwind,
)
from btsmc.batch.laws import M_COUNT, metrics_add, reference
from btsmc.controllers.pid import MEMORY_COLS
from btsmc.envelope import ENV_COLS, inside
from btsmc.mixer import MIX_COLS, mix, realised_u
from btsmc.position.law import inner_reference, position_law
from btsmc.position.metrics import position_accumulate
from btsmc.state import Vec3, Vec4
from btsmc.trajectories.paths import path_at

PID_COLS = MEMORY_COLS
"""a controller's memory row: PID's integrals and last steps, or SMC's diagnostics (8 each)"""

__all__ = [
    "CTRL_BTSMC",
    "CTRL_PID",
    "CTRL_SMC",
    "ENV_COLS",
    "MIX_COLS",
    "PID_COLS",
    "ControlLaw",
    "ControlRecord",
    "command",
    "controlled",
]


class ControlLaw(NamedTuple):
    """What a block's control step computes with: the controller, its constants and its state,
    one row per case (btsmc/batch/pack.py fills the rows from the per-case loop's own objects).
    """

    ctype: int
    """the controller: CTRL_PID, CTRL_SMC or CTRL_BTSMC"""
    control_dt: float
    """the control period [s]"""
    refs: np.ndarray
    """(cases, 4, REF_COLS) each channel's reference row (btsmc/signals.py `Signal.row`)"""
    mix: np.ndarray
    """(cases, MIX_COLS) the mixer's constants (btsmc/mixer.py `Mixer.constants`)"""
    env: np.ndarray
    """(cases, ENV_COLS) the flight envelope's bounds (btsmc/envelope.py `Envelope.constants`)"""
    model: np.ndarray
    """(cases, MODEL_COLS) the controller's nominal model (btsmc/controllers/base.py `model_row`)"""
    gains: np.ndarray
    """(cases, GAIN_COLS) PID's (`pid_gains`) or SMC's (`smc_gains`) constants"""
    bt_params: np.ndarray
    """(cases, 4, n) BTSMC's constants per channel (btsmc/controllers/btsmc_law.py)"""
    bt_memory: np.ndarray
    """(cases, m) BTSMC's state, updated in place (btsmc_law.py `memory_size`)"""
    memory: np.ndarray
    """(cases, PID_COLS) PID's integrals and last steps, or SMC's diagnostics, in place"""
    plan: np.ndarray
    """(cases, 4, STEP_COLS) the metrics' step plan (btsmc/metrics.py `step_plan`, padded)"""
    outer: np.ndarray
    """(cases,) 1.0 where a position loop sets phi, theta and z (references.position), else 0.0"""
    paths: np.ndarray
    """(cases, PATH_COLS) the position paths (btsmc/trajectories/paths.py `path_row`)"""
    path_coeffs: np.ndarray
    """(cases, segments, 3, POLY_COEFFS) their waypoint polynomials (zeros: none)"""
    pos_gains: np.ndarray
    """(cases, position GAIN_COLS) the position loop's gains (btsmc/position/law.py)"""
    pos_vehicle: np.ndarray
    """(cases, VEHICLE_COLS) the position loop's vehicle row (btsmc/position/outer.py)"""
    pos_memory: np.ndarray
    """(cases, position MEMORY_COLS) its integrals, in place"""
    pos_held: np.ndarray
    """(cases, 6) its last output (phi_d, theta_d, their rates and accelerations), in place"""
    pos_sub: np.ndarray
    """(cases,) int64 control steps per position-loop step"""
    pos_dt: np.ndarray
    """(cases,) the position loop's period [s]"""


class ControlRecord(NamedTuple):
    """What a block's control step writes down: the metrics and the kept samples."""

    keep: bool
    """whether to keep samples"""
    log_sub: int
    """keep every log_sub-th control sample"""
    acc: np.ndarray
    """(cases, METRIC_COLS) the metrics' accumulators (btsmc/metrics.py `accumulate`), in place"""
    kept_t: np.ndarray
    """(cases, samples) the kept samples' t [s]"""
    kept_x: np.ndarray
    """(cases, samples, 4) phi, theta, psi [rad], z [m]"""
    kept_ref: np.ndarray
    """(cases, samples, 4) the references, same order and units"""
    kept_u: np.ndarray
    """(cases, samples, 4) the commanded u1..u4 [N, N, N, N m or rad^2/s^2]"""
    pos_acc: np.ndarray
    """(cases, POSITION_METRIC_COLS) the position metrics' accumulators
    (btsmc/position/metrics.py `position_accumulate`), in place"""


@njit(cache=True)
def command(
    ctype: int,
    law: ControlLaw,
    c: int,
    t: float,
    s: tuple[float, float, float, float, float, float, float, float, float],
    speeds: Vec4,
    xd: Vec4,
    dxd: Vec4,
    ddxd: Vec4,
    wsq: np.ndarray,
) -> tuple[Vec4, bool]:
    """One control step of case `c`: the controller's u, the mixer's w_i^2 into `wsq`, and the
    anti-windup when the mixer gave something up; returns (u, any rotor saturated).

    ctype: the controller, law.ctype (a compile-time constant compiles that law alone,
    btsmc/batch/flown_law.py); law: the block's ControlLaw (case c's rows); t [s]; s: the state
    in State's field order (t, phi, theta, psi [rad], their rates [rad/s], z [m], z' [m/s]);
    speeds: (4,) the rotor speeds [rad/s]; xd, dxd, ddxd: (4,) the references and their two
    time derivatives; wsq: (4,) out, the commanded w_i^2 [rad^2/s^2]."""
    mx = law.mix[c]
    u = controller_u(ctype, law, c, t, s, speeds, xd, dxd, ddxd)
    w, r, limited = mix(mx, u)
    wsq[0], wsq[1], wsq[2], wsq[3] = w
    sat = limited and (
        r[0] - w[0] != 0.0 or r[1] - w[1] != 0.0 or r[2] - w[2] != 0.0 or r[3] - w[3] != 0.0
    )
    if sat and ctype != CTRL_SMC:  # SMC has no integrating state (Controller.realised)
        controller_unwind(ctype, law, c, t, s, u, realised_u(mx, w))
    return u, sat


@njit(cache=True, inline="always")
def controlled(
    ctype: int,
    c: int,
    t: float,
    xs: Vec4,
    dxs: Vec4,
    seen_xs: Vec4,
    seen_dxs: Vec4,
    sp: Vec4,
    pqr: Vec3,
    wsq: np.ndarray,
    law: ControlLaw,
    record: ControlRecord,
    pos: Vec3,
    vel: Vec3,
) -> tuple[Vec4, bool]:
    """One control step of case `c` at time t [s], for the kernels, in the loop's order
    (btsmc/loop.py): the references, the command (controller, mixer into `wsq`, anti-windup),
    the metrics, the kept sample, then the flight envelope. Returns (the commanded u1..u4,
    inside the envelope): False, the vehicle is lost.

    xs: (phi, theta, psi [rad], z [m]); dxs: their rates [rad/s, m/s]; seen_xs, seen_dxs:
    the same as the controller sees them (the estimate with sensors, docs/sensing.md; else xs
    and dxs themselves: the metrics and the envelope stay on xs and dxs); sp: the rotor speeds
    w_i [rad/s]; pqr: the body rates [rad/s]; wsq: (4,) out, the commanded w_i^2
    [rad^2/s^2]; law: the block's ControlLaw; record: the block's ControlRecord (written);
    pos, vel: the position [m] and velocity [m/s] (world x, y, z), which only a position loop
    reads (btsmc/position/outer.py's PositionLoop, step for step); ctype: the controller,
    law.ctype (a compile-time constant compiles that law alone: `command`)."""
    refs = law.refs
    acc = record.acc[c]
    k = int(acc[M_COUNT])
    if law.outer[c] != 0.0:  # the position loop sets phi, theta and z (docs/trajectories.md)
        p = path_at(law.paths[c], law.path_coeffs[c], t)
        r2 = reference(refs[c, 2], t)
        held = law.pos_held[c]
        if k % law.pos_sub[c] == 0:
            out = position_law(
                law.pos_gains[c], law.pos_vehicle[c], law.pos_memory[c], law.pos_dt[c], pos,
                vel, p, r2[0], r2[1], r2[2],
            )  # fmt: skip
            for i in range(6):
                held[i] = out[i]
        xd, dxd, ddxd = inner_reference(held, p, r2)
        position_accumulate(record.pos_acc[c], pos, (p[0], p[1], p[2]))
    else:
        r0 = reference(refs[c, 0], t)
        r1 = reference(refs[c, 1], t)
        r2 = reference(refs[c, 2], t)
        r3 = reference(refs[c, 3], t)
        xd = (r0[0], r1[0], r2[0], r3[0])
        dxd = (r0[1], r1[1], r2[1], r3[1])
        ddxd = (r0[2], r1[2], r2[2], r3[2])
    s = (t, xs[0], xs[1], xs[2], dxs[0], dxs[1], dxs[2], xs[3], dxs[3])
    seen = (
        t, seen_xs[0], seen_xs[1], seen_xs[2], seen_dxs[0], seen_dxs[1], seen_dxs[2],
        seen_xs[3], seen_dxs[3],
    )  # fmt: skip
    u, sat = command(ctype, law, c, t, seen, sp, xd, dxd, ddxd, wsq)
    metrics_add(acc, law.plan[c], t, xs, xd, u, sat)
    if record.keep and k % record.log_sub == 0:
        j = k // record.log_sub
        record.kept_t[c, j] = t
        for i in range(4):
            record.kept_x[c, j, i] = xs[i]
            record.kept_ref[c, j, i] = xd[i]
            record.kept_u[c, j, i] = u[i]
    return u, inside(law.env[c], s, pqr, xd)
