"""What both plants' kernels do for one case before its physics step n, in the loop's order
(btsmc/loop.py `run`): the disturbance at t = n dt, at a control step the control step
(btsmc/batch/control.py `control_step`: references, controller, mixer, anti-windup, metrics, kept
sample, flight envelope), then the rotors' lag (btsmc/plants/rotors.py). The kernels
(btsmc/batch/analytic.py, mujoco_laws.py) then step their plant and check its health.

The inputs are btsmc/batch/inputs.py's named structures. The functions are registered with numba
(`register_jitable`) rather than compiled on their own: each kernel compiles them into itself,
which spares numba a compilation (and a cache entry) per function on a cold start.
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from btsmc.batch.control import ControlLaw, ControlRecord, control_step
from btsmc.batch.inputs import Controls, Kept, Rotors, Timing
from btsmc.batch.laws import disturbance
from btsmc.plants.rotors import lagged

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


@register_jitable
def disturbed(c: int, controls: Controls) -> bool:
    """Whether case c has any disturbance (else `pushed` is all zeros)."""
    pushes = controls.pushes
    return pushes.shape[1] > 0 and pushes[c, 0, 1] >= 0.0


@register_jitable
def pushed(on: bool, pushes: np.ndarray, draws: np.ndarray, t: float) -> Vec4:
    """A case's disturbance at t [s]: (body torque x, y, z [N m], z force [N]). on: `disturbed`;
    pushes: (pushes, PUSH_COLS) its Controls.pushes row; draws: (noise pushes,) this step's
    standard normal draws of the case."""
    if on:
        return disturbance(pushes, draws, t)
    return (0.0, 0.0, 0.0, 0.0)


@register_jitable
def control_inputs(
    timing: Timing, controls: Controls, kept: Kept
) -> tuple[ControlLaw, ControlRecord]:
    """The block's arrays as the control step takes them (btsmc/batch/control.py ControlLaw,
    ControlRecord): the same arrays, no copy; built once per kernel call."""
    law = ControlLaw(
        timing.ctype, timing.control_dt, controls.refs, controls.mix, controls.env,
        controls.model, controls.gains, controls.bt_params, controls.bt_memory,
        controls.integral, controls.plan,
    )  # fmt: skip
    record = ControlRecord(
        timing.keep, timing.log_sub, controls.acc, kept.t, kept.x, kept.ref, kept.u
    )
    return law, record


@register_jitable
def control(
    c: int,
    t: float,
    xs: Vec4,
    dxs: Vec4,
    speeds: Vec4,
    pqr: Vec3,
    rotors: Rotors,
    law: ControlLaw,
    record: ControlRecord,
) -> bool:
    """Case c's control step at t [s] from its state: xs, dxs (phi, theta, psi [rad], z [m]) and
    their rates [rad/s, m/s], the rotor speeds [rad/s] and the body rates (p, q, r) [rad/s]; the
    mixer's w_i^2 go to rotors.command[c]. law, record: `control_inputs`. False: the vehicle
    left the flight envelope."""
    return control_step(c, t, xs, dxs, speeds, pqr, rotors.command[c], law, record)


@register_jitable
def acting(k: float, acting: np.ndarray, command: np.ndarray) -> Vec4:
    """The w_i^2 [rad^2/s^2] acting on a case over this physics step: its `command` (Rotors.command
    row), or behind it by the rotors' lag k (Rotors.lag; its Rotors.acting row `acting` updated
    in place)."""
    w = (command[0], command[1], command[2], command[3])
    if k < 1.0:
        now = lagged(k, (acting[0], acting[1], acting[2], acting[3]), w)
        acting[0], acting[1], acting[2], acting[3] = now
        return now
    return w
