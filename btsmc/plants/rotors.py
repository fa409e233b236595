"""The rotors as both plants drive them: the first-order lag of each w_i^2 and the speeds it gives
(docs/model.md#actuation, docs/allocation.md).

A rotor's w_i^2 follows its command with the vehicle's motor_time_constant_s: over a physics step
it closes a share k of its gap to the command (k = btsmc.vehicle.motor_lag_factor, exact for a
command held over the step; k = 1: at once). The functions are plain Python over floats and
tuples, called as they are by the per-case plants and registered with numba (`register_jitable`
returns the function unchanged) so that the batch's kernels compile this very source.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

Vec4 = tuple[float, float, float, float]


@register_jitable
def lagged(k: float, acting: Vec4, command: Vec4) -> Vec4:
    """The w_i^2 [rad^2/s^2] acting over this physics step: each of `acting` (last step's)
    closes a share k [1] of its gap to `command`."""
    return (
        acting[0] + k * (command[0] - acting[0]),
        acting[1] + k * (command[1] - acting[1]),
        acting[2] + k * (command[2] - acting[2]),
        acting[3] + k * (command[3] - acting[3]),
    )


@register_jitable
def speeds_of(w1: float, w2: float, w3: float, w4: float) -> Vec4:
    """The rotor speeds w_i [rad/s] of w_i^2 [rad^2/s^2]; 0 where w_i^2 <= 0 (`ideal` actuation
    lets a command go negative)."""
    return (
        math.sqrt(w1) if w1 > 0.0 else 0.0,
        math.sqrt(w2) if w2 > 0.0 else 0.0,
        math.sqrt(w3) if w3 > 0.0 else 0.0,
        math.sqrt(w4) if w4 > 0.0 else 0.0,
    )
