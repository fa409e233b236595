"""The paper's control-affine model, Eq. 13-14, with its coefficients from the vehicle.

docs/model.md#control-affine-form-eq-13-14 gives f1..f9 and b1..b3 for Table 1; this module derives
them from a `Vehicle` so that the analytic plant and the controllers' nominal model never hold a
number of their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from btsmc.vehicle import Vehicle


class YawConvention(StrEnum):
    """What u4 means (docs/model.md#yaw-conventions, docs/model.md#e1-yaw-drag-counted-twice).

    TORQUE: u4 is the yaw torque [N m] = C_d (w1^2 - w2^2 + w3^2 - w4^2); b3 = 1/J_z. Default.
    PAPER: u4 = w1^2 - w2^2 + w3^2 - w4^2 [rad^2/s^2]; the torque is C_d u4; b3 = C_d/J_z.
    """

    TORQUE = "torque"
    PAPER = "paper"


@dataclass(frozen=True, slots=True)
class ModelCoefficients:
    """f1..f9, b1..b3 of Eq. 13 (docs/model.md#control-affine-form-eq-13-14), for a vehicle and a
    yaw convention.

    f1, f4, f7 [1]; f2, f5, f8 [1/rad]; f3, f6 [s/rad... times rad/s of Xi-bar: 1/rad];
    f9 [1/s]; b1, b2 [rad/(N s^2)] (u2, u3 are forces in N; the torque is d u); b3 [rad/(N m s^2)]
    under TORQUE, [C_d/J_z] under PAPER; g [m/s^2]; mass [kg].
    """

    f1: float
    f2: float
    f3: float
    f4: float
    f5: float
    f6: float
    f7: float
    f8: float
    f9: float
    b1: float
    b2: float
    b3: float
    gravity: float
    mass: float

    @classmethod
    def from_vehicle(
        cls, vehicle: Vehicle, yaw: YawConvention = YawConvention.TORQUE
    ) -> ModelCoefficients:
        """The coefficients of Eq. 13-14 for `vehicle`, with u4 read in the `yaw` convention."""
        jx, jy, jz = vehicle.inertia_kgm2
        kfax, kfay, kfaz = vehicle.rotational_drag
        jr = vehicle.rotor_inertia_kgm2
        d = vehicle.arm_length_m
        b3 = 1.0 / jz if yaw is YawConvention.TORQUE else vehicle.yaw_drag_coeff / jz
        return cls(
            f1=(jy - jz) / jx,
            f2=-kfax / jx,
            f3=-jr / jx,
            f4=(jz - jx) / jy,
            f5=-kfay / jy,
            f6=jr / jy,
            f7=(jx - jy) / jz,
            f8=-kfaz / jz,
            f9=-vehicle.translational_drag[2] / vehicle.mass_kg,
            b1=d / jx,
            b2=d / jy,
            b3=b3,
            gravity=vehicle.gravity_m_s2,
            mass=vehicle.mass_kg,
        )
