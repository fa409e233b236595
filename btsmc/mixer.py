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
"""a difference between requested and realised u_i below this, relative to max(1, |u_i|), is
the mixer's rounding: the axis got what it asked (`given_up`)"""

_ZEROS = (0.0, 0.0, 0.0, 0.0)
_new = tuple.__new__

# The mixer's constants as one flat row (`Mixer.constants()`), the layout the laws below read:
# 1/(4 K_P), 1/(2 K_P), 1/(4 C_d), the yaw signs s1..s4, w_max^2 [rad^2/s^2], limits (1.0 on),
# K_P, C_d, priority (1.0: `priority`, 0.0: `clip`), sigma (the layout's yaw sign s1)
MX_A, MX_B, MX_C, MX_S, MX_HI, MX_LIMITS, MX_KP, MX_CD, MX_PRIORITY, MX_SIGMA = (
    0,
    1,
    2,
    3,
    7,
    8,
    9,
    10,
    11,
    12,
)
MIX_COLS = 13

MixerConstants = tuple[float, ...]
"""a row in the MX_* layout (a float64 array of MIX_COLS in the batch engine)"""


def given_up(requested: float, realised: float) -> float:
    """requested - realised, or 0.0 when that is rounding (GIVEN_UP_TOLERANCE).

    max(1.0, |requested|) is written as the comparison Python's max makes, so that the
    compiled copy (docs/batch.md) gives the same result for NaN too."""
    d = requested - realised
    a = abs(requested)
    scale = a if a > 1.0 else 1.0
    return d if abs(d) > GIVEN_UP_TOLERANCE * scale else 0.0


def channel_given_up(requested: Vec4, realised: Vec4) -> Vec4:
    """`given_up` per channel in CHANNELS order (phi u2, theta u3, psi u4, z u1), from the
    requested and the realised (u1..u4)."""
    return (
        given_up(requested[1], realised[1]),
        given_up(requested[2], realised[2]),
        given_up(requested[3], realised[3]),
        given_up(requested[0], realised[0]),
    )


def prioritise(k: MixerConstants, t: float, r: float, p: float, y: float) -> Vec4:
    """The priority rule on Eq. 11's parts [rad^2/s^2]: collective t = u1/(4 K_P), roll
    r = u2/(2 K_P), pitch p = u3/(2 K_P), yaw y = u4/(4 C_d) (docs/allocation.md).

    Rotors 1, 3 get t -+ r + sigma y, rotors 2, 4 get t -+ p - sigma y (sigma = +-1, the
    layout's yaw sign). In order: (1) roll and pitch, each kept up to half the range (the
    most one pair of rotors can make); (2) yaw, kept up to what the two pairs have left,
    (H - |r| - |p|) / 2; (3) the collective, moved into the interval that keeps all four
    rotors in [0, H]. A NaN part propagates to every rotor (the run's health check ends it).
    max and min are written as the comparisons Python's make (signed zeros come out alike).
    """
    hi = k[MX_HI]
    half = 0.5 * hi
    r = half if r > half else (-half if r < -half else r)
    p = half if p > half else (-half if p < -half else p)
    ar, ap = abs(r), abs(p)
    y_max = 0.5 * (hi - ar - ap)
    y = y_max if y > y_max else (-y_max if y < -y_max else y)
    sy = k[MX_SIGMA] * y
    lo1, lo2 = ar - sy, ap + sy
    lo = lo2 if lo2 > lo1 else lo1  # max(lo1, lo2)
    top1, top2 = hi - ar - sy, hi - ap + sy
    top = top2 if top2 < top1 else top1  # min(top1, top2)
    if lo > top:  # an empty interval, only by rounding
        lo = top = 0.5 * (lo + top)
    t = top if t > top else (lo if t < lo else t)
    return (t - r + sy, t - p - sy, t + r + sy, t + p - sy)


def mix(k: MixerConstants, u: Vec4) -> tuple[Vec4, Vec4, bool]:
    """Eq. 11 under the rotor limits: (the applied w_i^2, Eq. 11's unclamped w_i^2 [rad^2/s^2],
    whether the limits acted). A command within the limits is passed on as it is (NaN too: it
    fails no comparison); one past them goes to the allocation rule, then each w_i^2 is clamped
    to [0, w_max^2]."""
    a_w, b, c_w, s0, s1, s2, s3, hi, limits, _, _, priority, _ = k
    u1, u2, u3, u4 = u
    a, c = u1 * a_w, u4 * c_w
    r1 = a - u2 * b + c * s0
    r2 = a - u3 * b + c * s1
    r3 = a + u2 * b + c * s2
    r4 = a + u3 * b + c * s3
    r = (r1, r2, r3, r4)
    if limits == 0.0 or (
        # within the limits (a NaN fails every comparison and passes here, as it used to)
        not (r1 < 0.0 or r1 > hi or r2 < 0.0 or r2 > hi)
        and not (r3 < 0.0 or r3 > hi or r4 < 0.0 or r4 > hi)
    ):
        return r, r, False
    if priority != 0.0:
        w1, w2, w3, w4 = prioritise(k, u1 * a_w, u2 * b, u3 * b, u4 * c_w)
    else:
        w1, w2, w3, w4 = r1, r2, r3, r4
    w1 = hi if w1 > hi else (0.0 if w1 < 0.0 else w1)
    w2 = hi if w2 > hi else (0.0 if w2 < 0.0 else w2)
    w3 = hi if w3 > hi else (0.0 if w3 < 0.0 else w3)
    w4 = hi if w4 > hi else (0.0 if w4 < 0.0 else w4)
    return (w1, w2, w3, w4), r, True


def realised_u(k: MixerConstants, w: Vec4) -> Vec4:
    """Eq. 10: the (u1..u4) that the w_i^2 produce."""
    w1, w2, w3, w4 = w
    kp, cd = k[MX_KP], k[MX_CD]
    return (
        kp * (w1 + w2 + w3 + w4),
        kp * (w3 - w1),
        kp * (w4 - w2),
        cd * (k[MX_S] * w1 + k[MX_S + 1] * w2 + k[MX_S + 2] * w3 + k[MX_S + 3] * w4),
    )


_UNSATURATED = (False, False, False, False)


def mixer_outputs(
    k: MixerConstants, u: Vec4
) -> tuple[Vec4, Vec4, Vec4, tuple[bool, bool, bool, bool], Vec4, bool]:
    """`mix` and what the rotors make of it (Eq. 11, then Eq. 10; docs/model.md,
    docs/allocation.md): (the applied w_i^2 [rad^2/s^2], the rotor speeds w_i =
    sqrt(max(w_i^2, 0)) [rad/s], the realised (u1..u4), per rotor whether the limits changed
    its w_i^2, the saturation: Eq. 11's w_i^2 minus the applied one [rad^2/s^2] (zeros when
    the limits did not act), whether the limits acted). `Mixer.__call__` and the compiled
    engine's log encoder (btsmc/single/encode.py) both call it."""
    w, r, limited = mix(k, u)
    realised = realised_u(k, w)
    w1, w2, w3, w4 = w
    if limited:
        lost = (r[0] - w1, r[1] - w2, r[2] - w3, r[3] - w4)
        saturated = (lost[0] != 0.0, lost[1] != 0.0, lost[2] != 0.0, lost[3] != 0.0)
    else:
        lost, saturated = _ZEROS, _UNSATURATED
    speeds = (
        math.sqrt(w1) if w1 > 0.0 else 0.0,
        math.sqrt(w2) if w2 > 0.0 else 0.0,
        math.sqrt(w3) if w3 > 0.0 else 0.0,
        math.sqrt(w4) if w4 > 0.0 else 0.0,
    )
    return w, speeds, realised, saturated, lost, limited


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
        if allocation == "priority" and not (s[0] == s[2] == -s[1] == -s[3] and abs(s[0]) == 1):
            raise ValueError(f"priority allocation needs yaw signs (+-1, -+1, +-1, -+1), not {s}")
        self._k: MixerConstants = (
            1.0 / (4.0 * kp),  # u1 weight, Eq. 11
            1.0 / (2.0 * kp),  # u2, u3 weight
            1.0 / (4.0 * cd),  # u4 weight
            *s,
            self.omega_sq_max,
            1.0 if limits else 0.0,
            kp,
            cd,
            1.0 if allocation == "priority" else 0.0,
            float(s[0]),
        )

    def constants(self) -> MixerConstants:
        """The mixer's constants as one row in the MX_* layout (MIX_COLS floats), the first
        argument of `mix`, `prioritise` and `realised_u`: what the batch engine packs."""
        return self._k

    def to_omega_sq(self, u: Vec4) -> Vec4:
        """Eq. 11 in closed form, unclamped: w_i^2 [rad^2/s^2] for (u1..u4)."""
        return mix(self._k, u)[1]

    def to_u(self, omega_sq: Vec4) -> Vec4:
        """Eq. 10: (u1..u4) produced by w_i^2."""
        return realised_u(self._k, omega_sq)

    def __call__(self, u: Vec4) -> MixerOutput:
        """Map a command to rotor speeds, within the rotors' limits when they are on (`mix`),
        with what the rotors realise (Eq. 10) and what each axis gave up."""
        w, speeds, realised, saturated, lost, limited = mixer_outputs(self._k, u)
        if limited:
            given = (
                given_up(u[0], realised[0]),
                given_up(u[1], realised[1]),
                given_up(u[2], realised[2]),
                given_up(u[3], realised[3]),
            )
        else:
            given = _ZEROS
        # tuple.__new__ builds the NamedTuple without its Python-level __new__ (every step)
        return _new(MixerOutput, (w, speeds, realised, saturated, lost, given))


class MixerSpec(BaseModel):
    """The scenario's `mixer:` block (docs/scenarios.md, docs/allocation.md)."""

    model_config = STRICT

    allocation: Allocation = "priority"
    """the rule for a command past the rotor limits: `priority` or `clip` (unused under `ideal`)"""
