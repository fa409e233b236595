"""The mixer: (u1..u4) to rotor speeds and back (Eq. 10 and its inverse Eq. 11, docs/model.md).

u1 is the total thrust [N]; u2 and u3 are differential forces [N] (the torques are d u2, d u3);
u4 is the yaw command, a torque [N m] under the `torque` convention or sum(+-w^2) [rad^2/s^2]
under `paper` (docs/model.md, the yaw convention).

Actuator limits live here, as their own block. With limits off (`ideal` actuation) w_i^2 may be
negative: the plant then realises (u1..u4) exactly, as the paper's simulation did. With limits on
(`rotors`), every w_i^2 stays in [0, w_max^2], and a command the rotors cannot make is allocated
by one of two rules (docs/allocation.md):

  clip      each rotor's w_i^2 of Eq. 11 clamped on its own (the axes lose what they lose)
  priority  (default) roll and pitch kept first, then yaw, then the collective thrust: the
            differential of the higher-priority axes is kept and the lower ones shrink or shift
            into what the rotors have left (the sequential desaturation of multirotor autopilots)

A command Eq. 11 can realise within the limits maps exactly as Eq. 11 under either rule (the same
arithmetic, bit for bit). What each axis gave up, the requested u minus the realised u of Eq. 10,
is in `MixerOutput.given_up` (exactly 0 on an axis the limits did not touch).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from pydantic import BaseModel

from btsmc.dynamics import YawConvention
from btsmc.errors import STRICT
from btsmc.state import Vec4
from btsmc.vehicle import Vehicle

Allocation = Literal["clip", "priority"]
ALLOCATIONS: tuple[str, ...] = ("priority", "clip")
"""the allocation rules under rotor limits; the first is the default"""

GIVEN_UP_TOLERANCE = 1e-9
"""a given-up amount below this fraction of the axis's full range is rounding, reported as 0"""

_ZEROS = (0.0, 0.0, 0.0, 0.0)


class MixerOutput(NamedTuple):
    """What the mixer hands the plant, and what it had to give up.

    omega_sq: w_i^2 [rad^2/s^2] to apply (negative only with limits off).
    rotor_speeds: w_i [rad/s], sqrt(max(w_i^2, 0)).
    realised_u: (u1..u4) that omega_sq produces through Eq. 10.
    saturated: True for each rotor whose w_i^2 the limits changed from Eq. 11's.
    saturation: w_i^2 of Eq. 11 minus the applied w_i^2 [rad^2/s^2] (0 when not saturated).
    given_up: requested minus realised (u1..u4) [N, N, N, N m or rad^2/s^2]; 0 on an axis the
        limits left alone.
    """

    omega_sq: Vec4
    rotor_speeds: Vec4
    realised_u: Vec4
    saturated: tuple[bool, bool, bool, bool]
    saturation: Vec4
    given_up: Vec4 = _ZEROS

    @property
    def any_saturated(self) -> bool:
        s = self.saturated
        return s[0] or s[1] or s[2] or s[3]


class Mixer:
    """Eq. 10 (forward, w^2 -> u) and Eq. 11 (inverse, u -> w^2) with rotor limits.

    Args:
        vehicle: the vehicle whose K_P, C_d, layout and w_max the mixer uses.
        yaw: what u4 means (the controller's yaw convention).
        limits: True (`rotors` actuation): 0 <= w_i^2 <= w_max^2; False (`ideal`): none.
        allocation: `priority` (default) or `clip`, the rule for a command past the limits.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        yaw: YawConvention = YawConvention.TORQUE,
        limits: bool = True,
        allocation: Allocation = "priority",
    ) -> None:
        if allocation not in ALLOCATIONS:
            raise ValueError(f"allocation must be one of {ALLOCATIONS}, not {allocation!r}")
        kp = vehicle.thrust_coeff
        cd = vehicle.yaw_drag_coeff if yaw is YawConvention.TORQUE else 1.0
        s = vehicle.yaw_signs
        self.yaw = yaw
        self.limits = limits
        self.allocation = allocation
        self.omega_sq_max = vehicle.omega_max_rad_s**2
        # Eq. 10, rows u1..u4, columns w1^2..w4^2 (plus layout, docs/model.md)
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
        if allocation == "priority" and not (s[0] == s[2] == -s[1] == -s[3] and abs(s[0]) == 1):
            raise ValueError(f"priority allocation needs yaw signs (+-1, -+1, +-1, -+1), not {s}")
        self._sigma = s[0]
        hi = self.omega_sq_max
        # the full range of each axis, for the rounding tolerance of `given_up`
        self._tolerance = tuple(
            GIVEN_UP_TOLERANCE * r
            for r in (4.0 * kp * hi, 2.0 * kp * hi, 2.0 * kp * hi, 4.0 * cd * hi)
        )
        self._unsaturated = (False, False, False, False)
        self._nothing_lost = _ZEROS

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

        Scalar and unrolled (it runs every control step): Eq. 11 as `to_omega_sq`; a command
        within the limits is passed on as it is (NaN too: it fails no comparison); one past them
        goes to the allocation rule.
        """
        u1, u2, u3, u4 = u
        a, b, c = u1 * self._a, self._b, u4 * self._c
        s = self._signs
        r1 = a - u2 * b + c * s[0]
        r2 = a - u3 * b + c * s[1]
        r3 = a + u2 * b + c * s[2]
        r4 = a + u3 * b + c * s[3]
        hi = self.omega_sq_max
        if not self.limits or (
            # within the limits (a NaN fails every comparison and passes here, as it used to)
            not (r1 < 0.0 or r1 > hi or r2 < 0.0 or r2 > hi)
            and not (r3 < 0.0 or r3 > hi or r4 < 0.0 or r4 > hi)
        ):
            w1, w2, w3, w4 = r1, r2, r3, r4
            saturated = self._unsaturated
            lost = self._nothing_lost
            given_up = self._nothing_lost
        else:
            if self.allocation == "priority":
                w1, w2, w3, w4 = self._prioritise(u1 * self._a, u2 * b, u3 * b, u4 * self._c)
            else:
                w1, w2, w3, w4 = r1, r2, r3, r4
            w1 = hi if w1 > hi else (0.0 if w1 < 0.0 else w1)
            w2 = hi if w2 > hi else (0.0 if w2 < 0.0 else w2)
            w3 = hi if w3 > hi else (0.0 if w3 < 0.0 else w3)
            w4 = hi if w4 > hi else (0.0 if w4 < 0.0 else w4)
            l1, l2, l3, l4 = r1 - w1, r2 - w2, r3 - w3, r4 - w4
            lost = (l1, l2, l3, l4)
            saturated = (l1 != 0.0, l2 != 0.0, l3 != 0.0, l4 != 0.0)
            given_up = None
        sqrt = math.sqrt
        kp, cd = self._kp, self._cd
        realised = (
            kp * (w1 + w2 + w3 + w4),
            kp * (w3 - w1),
            kp * (w4 - w2),
            cd * (s[0] * w1 + s[1] * w2 + s[2] * w3 + s[3] * w4),
        )
        if given_up is None:
            tol = self._tolerance
            d1, d2 = u1 - realised[0], u2 - realised[1]
            d3, d4 = u3 - realised[2], u4 - realised[3]
            given_up = (
                d1 if abs(d1) > tol[0] else 0.0,
                d2 if abs(d2) > tol[1] else 0.0,
                d3 if abs(d3) > tol[2] else 0.0,
                d4 if abs(d4) > tol[3] else 0.0,
            )
        return MixerOutput(
            (w1, w2, w3, w4),
            (
                sqrt(w1) if w1 > 0.0 else 0.0,
                sqrt(w2) if w2 > 0.0 else 0.0,
                sqrt(w3) if w3 > 0.0 else 0.0,
                sqrt(w4) if w4 > 0.0 else 0.0,
            ),
            realised,
            saturated,
            lost,
            given_up,
        )

    def _prioritise(self, t: float, r: float, p: float, y: float) -> Vec4:
        """The priority rule on Eq. 11's parts [rad^2/s^2]: collective t = u1/(4 K_P), roll
        r = u2/(2 K_P), pitch p = u3/(2 K_P), yaw y = u4/(4 C_d) (docs/allocation.md).

        Rotors 1, 3 get t -+ r + sigma y, rotors 2, 4 get t -+ p - sigma y (sigma = +-1, the
        layout's yaw sign). In order: (1) roll and pitch, each kept up to half the range (the
        most one pair of rotors can make); (2) yaw, kept up to what the two pairs have left,
        (H - |r| - |p|) / 2; (3) the collective, moved into the interval that keeps all four
        rotors in [0, H]. A NaN part propagates to every rotor (the run's health check ends it).
        """
        hi = self.omega_sq_max
        half = 0.5 * hi
        r = half if r > half else (-half if r < -half else r)
        p = half if p > half else (-half if p < -half else p)
        ar, ap = abs(r), abs(p)
        y_max = 0.5 * (hi - ar - ap)
        y = y_max if y > y_max else (-y_max if y < -y_max else y)
        sy = self._sigma * y
        lo = max(ar - sy, ap + sy)
        top = min(hi - ar - sy, hi - ap + sy)
        if lo > top:  # an empty interval, only by rounding
            lo = top = 0.5 * (lo + top)
        t = top if t > top else (lo if t < lo else t)
        return (t - r + sy, t - p - sy, t + r + sy, t + p - sy)


class MixerSpec(BaseModel):
    """The scenario's `mixer:` block (docs/scenarios.md, docs/allocation.md)."""

    model_config = STRICT

    allocation: Allocation = "priority"
    """the rule for a command past the rotor limits: `priority` or `clip` (unused under `ideal`)"""
