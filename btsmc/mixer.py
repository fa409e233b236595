"""The mixer: (u1..u4) to rotor speeds and back (Eq. 10 and its inverse Eq. 11, SPEC.md B§1.2).

u1 is the total thrust [N]; u2 and u3 are differential forces [N] (the torques are d u2, d u3);
u4 is the yaw command, a torque [N m] under the `torque` convention or sum(+-w^2) [rad^2/s^2]
under `paper` (SPEC.md B§1.5(a)).

Actuator saturation lives here, as its own block (STYLE.md 1b): with limits on, w_i^2 is clamped
to [0, w_max^2] and the mixer tells the caller which rotors saturated and by how much. With
limits off (`ideal` actuation, SPEC.md Part A.2) w_i^2 may be negative: the plant then realises
(u1..u4) exactly, as the paper's simulation did.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from btsmc.dynamics import YawConvention
from btsmc.state import Vec4
from btsmc.vehicle import Vehicle


class MixerOutput(NamedTuple):
    """What the mixer hands the plant, and what it had to give up.

    omega_sq: w_i^2 [rad^2/s^2] to apply (negative only with limits off).
    rotor_speeds: w_i [rad/s], sqrt(max(w_i^2, 0)).
    realised_u: (u1..u4) that omega_sq produces through Eq. 10.
    saturated: True for each rotor whose w_i^2 was clamped.
    saturation: w_i^2 clamped away, requested minus applied [rad^2/s^2] (0 when not saturated).
    """

    omega_sq: Vec4
    rotor_speeds: Vec4
    realised_u: Vec4
    saturated: tuple[bool, bool, bool, bool]
    saturation: Vec4

    @property
    def any_saturated(self) -> bool:
        s = self.saturated
        return s[0] or s[1] or s[2] or s[3]


class Mixer:
    """Eq. 10 (forward, w^2 -> u) and Eq. 11 (inverse, u -> w^2) with rotor limits."""

    def __init__(
        self,
        vehicle: Vehicle,
        yaw: YawConvention = YawConvention.TORQUE,
        limits: bool = True,
    ) -> None:
        kp = vehicle.thrust_coeff
        cd = vehicle.yaw_drag_coeff if yaw is YawConvention.TORQUE else 1.0
        s = vehicle.yaw_signs
        self.yaw = yaw
        self.limits = limits
        self.omega_sq_max = vehicle.omega_max_rad_s**2
        # Eq. 10, rows u1..u4, columns w1^2..w4^2 (plus layout, SPEC.md B§1.2)
        self.matrix = np.array(
            [
                [kp, kp, kp, kp],
                [-kp, 0.0, kp, 0.0],
                [0.0, -kp, 0.0, kp],
                [cd * s[0], cd * s[1], cd * s[2], cd * s[3]],
            ]
        )
        self.inverse = np.linalg.inv(self.matrix)
        self._a = 1.0 / (4.0 * kp)  # u1 weight, Eq. 11
        self._b = 1.0 / (2.0 * kp)  # u2, u3 weight
        self._c = 1.0 / (4.0 * cd)  # u4 weight
        self._kp = kp
        self._cd = cd
        self._signs = s
        self._unsaturated = (False, False, False, False)
        self._nothing_lost = (0.0, 0.0, 0.0, 0.0)

    def to_omega_sq(self, u: Vec4) -> Vec4:
        """Eq. 11 in closed form, unclamped: w_i^2 [rad^2/s^2] for (u1..u4)."""
        u1, u2, u3, u4 = u
        a, b, c = u1 * self._a, self._b, u4 * self._c
        s = self._signs
        return (
            a - u2 * b + c * s[0],
            a - u3 * b + c * s[1],
            a + u2 * b + c * s[2],
            a + u3 * b + c * s[3],
        )

    def to_u(self, omega_sq: Vec4) -> Vec4:
        """Eq. 10: (u1..u4) produced by w_i^2."""
        w1, w2, w3, w4 = omega_sq
        kp, cd, s = self._kp, self._cd, self._signs
        return (
            kp * (w1 + w2 + w3 + w4),
            kp * (w3 - w1),
            kp * (w4 - w2),
            cd * (s[0] * w1 + s[1] * w2 + s[2] * w3 + s[3] * w4),
        )

    def __call__(self, u: Vec4) -> MixerOutput:
        """Map a command to rotor speeds, within the rotors' limits when they are on.

        Scalar and unrolled (it runs every control step): the same arithmetic as `to_omega_sq`,
        clamping to [0, w_max^2] (NaN passes through, as min(max(w, 0), hi) lets it) and `to_u`.
        """
        u1, u2, u3, u4 = u
        a, b, c = u1 * self._a, self._b, u4 * self._c
        s = self._signs
        r1 = a - u2 * b + c * s[0]
        r2 = a - u3 * b + c * s[1]
        r3 = a + u2 * b + c * s[2]
        r4 = a + u3 * b + c * s[3]
        if not self.limits:
            w1, w2, w3, w4 = r1, r2, r3, r4
            saturated = self._unsaturated
            lost = self._nothing_lost
        else:
            hi = self.omega_sq_max
            w1 = hi if r1 > hi else (0.0 if r1 < 0.0 else r1)
            w2 = hi if r2 > hi else (0.0 if r2 < 0.0 else r2)
            w3 = hi if r3 > hi else (0.0 if r3 < 0.0 else r3)
            w4 = hi if r4 > hi else (0.0 if r4 < 0.0 else r4)
            l1, l2, l3, l4 = r1 - w1, r2 - w2, r3 - w3, r4 - w4
            lost = (l1, l2, l3, l4)
            saturated = (l1 != 0.0, l2 != 0.0, l3 != 0.0, l4 != 0.0)
        sqrt = math.sqrt
        kp, cd = self._kp, self._cd
        return MixerOutput(
            (w1, w2, w3, w4),
            (
                sqrt(w1) if w1 > 0.0 else 0.0,
                sqrt(w2) if w2 > 0.0 else 0.0,
                sqrt(w3) if w3 > 0.0 else 0.0,
                sqrt(w4) if w4 > 0.0 else 0.0,
            ),
            (
                kp * (w1 + w2 + w3 + w4),
                kp * (w3 - w1),
                kp * (w4 - w2),
                cd * (s[0] * w1 + s[1] * w2 + s[2] * w3 + s[3] * w4),
            ),
            saturated,
            lost,
        )
