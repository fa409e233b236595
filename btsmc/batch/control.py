"""One case's control step, compiled with numba for both plants' kernels: the references, the
controller, the mixer under the rotor limits, the anti-windup that follows a saturated step, the
metrics, the kept sample and the flight envelope, in the loop's order (btsmc/loop.py). The rotors'
lag is btsmc/plants/rotors.py's, called by btsmc/batch/step.py.

Every law here is the domain module's own function, compiled in (btsmc/batch/laws.py lists
them): `command` and `control_step` only route a case's array rows to them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from btsmc.batch.laws import M_COUNT, metrics_add, reference
from btsmc.controllers.base import input_gains
from btsmc.controllers.btsmc_law import btsmc_law, btsmc_unwind
from btsmc.controllers.pid import MEMORY_COLS, pid_law, pid_unwind
from btsmc.controllers.smc import smc_law
from btsmc.envelope import ENV_COLS, inside
from btsmc.mixer import MIX_COLS, channel_given_up, mix, realised_u
from btsmc.state import Vec3, Vec4

CTRL_PID, CTRL_SMC, CTRL_BTSMC = 0, 1, 2

PID_COLS = MEMORY_COLS
"""a controller's memory row: PID's integrals and last steps, or SMC's diagnostics (8 each)"""

__all__ = [
    "ENV_COLS",
    "MIX_COLS",
    "PID_COLS",
    "ControlLaw",
    "ControlRecord",
    "command",
    "control_step",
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


@njit(cache=True)
def command(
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

    law: the block's ControlLaw (case c's rows); t [s]; s: the state in State's field order
    (t, phi, theta, psi [rad], their rates [rad/s], z [m], z' [m/s]); speeds: (4,) the rotor
    speeds [rad/s]; xd, dxd, ddxd: (4,) the references and their two time derivatives; wsq:
    (4,) out, the commanded w_i^2 [rad^2/s^2]."""
    ctype = law.ctype
    mx, model, gains = law.mix[c], law.model[c], law.gains[c]
    bt_params, bt_memory, memory = law.bt_params[c], law.bt_memory[c], law.memory[c]
    if ctype == CTRL_BTSMC:
        g = input_gains(model, s[1], s[2])
        xs = (s[1], s[2], s[3], s[7])
        dxs = (s[4], s[5], s[6], s[8])
        u = btsmc_law(t, xs, dxs, xd, dxd, ddxd, g, bt_params, bt_memory)
    elif ctype == CTRL_SMC:
        u = smc_law(gains, model, s, speeds, xd, dxd, ddxd, memory)
    else:
        u = pid_law(gains, model, memory, law.control_dt, s, xd, dxd, ddxd)
    w, r, limited = mix(mx, u)
    wsq[0], wsq[1], wsq[2], wsq[3] = w
    sat = limited and (
        r[0] - w[0] != 0.0 or r[1] - w[1] != 0.0 or r[2] - w[2] != 0.0 or r[3] - w[3] != 0.0
    )
    if sat and ctype != CTRL_SMC:  # SMC has no integrating state (Controller.realised)
        got = realised_u(mx, w)
        if ctype == CTRL_BTSMC:
            g = input_gains(model, s[1], s[2])
            btsmc_unwind(t, channel_given_up(u, got), g, bt_params, bt_memory)
        else:
            pid_unwind(gains, memory, u, got)
    return u, sat


@njit(cache=True)
def control_step(
    c: int,
    t: float,
    xs: Vec4,
    dxs: Vec4,
    sp: Vec4,
    pqr: Vec3,
    wsq: np.ndarray,
    law: ControlLaw,
    record: ControlRecord,
) -> bool:
    """`controlled` without the command: False when the vehicle is lost."""
    return controlled(c, t, xs, dxs, sp, pqr, wsq, law, record)[1]


@njit(cache=True)
def controlled(
    c: int,
    t: float,
    xs: Vec4,
    dxs: Vec4,
    sp: Vec4,
    pqr: Vec3,
    wsq: np.ndarray,
    law: ControlLaw,
    record: ControlRecord,
) -> tuple[Vec4, bool]:
    """One control step of case `c` at time t [s], for the kernels, in the loop's order
    (btsmc/loop.py): the references, the command (controller, mixer into `wsq`, anti-windup),
    the metrics, the kept sample, then the flight envelope. Returns (the commanded u1..u4,
    inside the envelope): False, the vehicle is lost.

    xs: (phi, theta, psi [rad], z [m]); dxs: their rates [rad/s, m/s]; sp: the rotor speeds
    w_i [rad/s]; pqr: the body rates [rad/s]; wsq: (4,) out, the commanded w_i^2
    [rad^2/s^2]; law: the block's ControlLaw; record: the block's ControlRecord (written)."""
    refs = law.refs
    r0 = reference(refs[c, 0], t)
    r1 = reference(refs[c, 1], t)
    r2 = reference(refs[c, 2], t)
    r3 = reference(refs[c, 3], t)
    xd = (r0[0], r1[0], r2[0], r3[0])
    dxd = (r0[1], r1[1], r2[1], r3[1])
    ddxd = (r0[2], r1[2], r2[2], r3[2])
    s = (t, xs[0], xs[1], xs[2], dxs[0], dxs[1], dxs[2], xs[3], dxs[3])
    u, sat = command(law, c, t, s, sp, xd, dxd, ddxd, wsq)
    acc = record.acc[c]
    k = int(acc[M_COUNT])
    metrics_add(acc, law.plan[c], t, xs, xd, u, sat)
    if record.keep and k % record.log_sub == 0:
        j = k // record.log_sub
        record.kept_t[c, j] = t
        for i in range(4):
            record.kept_x[c, j, i] = xs[i]
            record.kept_ref[c, j, i] = xd[i]
            record.kept_u[c, j, i] = u[i]
    return u, inside(law.env[c], s, pqr, xd)
