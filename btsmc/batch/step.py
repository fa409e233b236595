"""What both plants' kernels do for one case before its physics step n, in the loop's order
(btsmc/loop.py `run`): the disturbance at t = n dt and, after the kernel's control step
(btsmc/batch/control.py `controlled`), the rotors' lag (btsmc/plants/rotors.py). The kernels
(btsmc/batch/analytic.py, mujoco_laws.py) then step their plant and check its health.

The functions are registered with numba
(`register_jitable`) rather than compiled on their own: each kernel compiles them into itself,
which spares numba a compilation (and a cache entry) per function on a cold start.
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from btsmc.batch.laws import disturbance
from btsmc.plants.rotors import lagged
from btsmc.state import Vec4


@register_jitable
def disturbed(pushes: np.ndarray) -> bool:
    """Whether a case with these (pushes, PUSH_COLS) rows has any disturbance (else `pushed` is
    all zeros)."""
    return pushes.shape[0] > 0 and pushes[0, 1] >= 0.0


@register_jitable
def pushed(on: bool, pushes: np.ndarray, draws: np.ndarray, t: float) -> Vec4:
    """A case's disturbance at t [s]: (body torque x, y, z [N m], z force [N]). on: `disturbed`;
    pushes: (pushes, PUSH_COLS) the case's row of the block's pushes; draws: (noise pushes,) this step's
    standard normal draws of the case."""
    if on:
        return disturbance(pushes, draws, t)
    return (0.0, 0.0, 0.0, 0.0)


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
