"""What both plants' kernels do for one case before its physics step n, in the loop's order
(btsmc/loop.py `run`): the disturbance at t = n dt, at a control step the control step
(btsmc/batch/control.py `control_step`: references, controller, mixer, anti-windup, metrics, kept
sample, flight envelope), then the rotors' lag (btsmc/plants/rotors.py). The kernels
(btsmc/batch/analytic.py, mujoco_laws.py) then step their plant and check its health.

The inputs are btsmc/batch/inputs.py's named structures.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from btsmc.batch.control import control_step
from btsmc.batch.inputs import Controls, Kept, Rotors, Timing
from btsmc.batch.laws import disturbance
from btsmc.plants.rotors import lagged

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


@njit(cache=True)
def pushed(c: int, t: float, controls: Controls, draws: np.ndarray) -> Vec4:
    """Case c's disturbance at t [s]: (body torque x, y, z [N m], z force [N]); `draws`:
    (noise pushes,) this step's standard normal draws of the case."""
    pushes = controls.pushes
    if pushes.shape[1] > 0 and pushes[c, 0, 1] >= 0.0:
        return disturbance(pushes[c], draws, t)
    return (0.0, 0.0, 0.0, 0.0)


@njit(cache=True)
def control(
    c: int,
    t: float,
    xs: Vec4,
    dxs: Vec4,
    speeds: Vec4,
    z_rate: float,
    pqr: Vec3,
    timing: Timing,
    controls: Controls,
    rotors: Rotors,
    kept: Kept,
) -> bool:
    """Case c's control step at t [s] from its state: xs, dxs (phi, theta, psi [rad], z [m]) and
    their rates, the rotor speeds [rad/s], z' [m/s] and the body rates (p, q, r) [rad/s]; the
    mixer's w_i^2 go to rotors.command[c]. False: the vehicle left the flight envelope."""
    return control_step(
        c, t, xs, dxs, speeds, z_rate, pqr, timing.ctype, timing.control_dt, controls.refs,
        controls.mix, controls.model, controls.gains, controls.bt_params, controls.bt_memory,
        controls.integral, rotors.command[c], controls.acc, controls.plan, controls.env,
        timing.keep, timing.log_sub, kept.t, kept.x, kept.ref, kept.u,
    )  # fmt: skip


@njit(cache=True)
def acting(c: int, rotors: Rotors) -> Vec4:
    """The w_i^2 [rad^2/s^2] acting on case c over this physics step: the command, or behind it
    by the rotors' lag (rotors.acting[c] updated in place)."""
    w = rotors.command[c]
    command = (w[0], w[1], w[2], w[3])
    k = rotors.lag[c]
    if k < 1.0:
        a = rotors.acting[c]
        now = lagged(k, (a[0], a[1], a[2], a[3]), command)
        a[0], a[1], a[2], a[3] = now
        return now
    return command
