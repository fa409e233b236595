"""The values that cross the seams: the vehicle state, the reference, the disturbance.

State is a value (docs/architecture.md): the plant returns it, the controller reads it, the
recorder logs it. The controller never reads MuJoCo's MjData.

The three are immutable NamedTuples rather than frozen dataclasses: the loop makes a State every
physics step, and a NamedTuple is built several times faster (benchmarks/bench_step.py).
"""

from __future__ import annotations

from typing import NamedTuple

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


class State(NamedTuple):
    """Vehicle state at time `t` (docs/model.md#state).

    The controlled channels are ZYX Euler angles (phi roll about x, theta pitch about y, psi yaw
    about z) [rad], their time derivatives [rad/s] (from the body rates through the inverse of
    Eq. 3), and the height z [m] with its rate [m/s]. Position, velocity, the attitude quaternion
    and the body rates ride along for logging and for the 3-D view.
    """

    t: float
    """simulation time [s]"""
    phi: float
    theta: float
    psi: float
    phi_rate: float
    theta_rate: float
    psi_rate: float
    z: float
    z_rate: float
    position: Vec3
    """CoM position in the world frame, z up [m]"""
    velocity: Vec3
    """CoM velocity in the world frame [m/s]"""
    quat_xyzw: tuple[float, float, float, float]
    """attitude, body to world, as x, y, z, w (Foxglove's order; MuJoCo's is w, x, y, z)"""
    body_rates: Vec3
    """angular velocity in the body frame, (p, q, r) [rad/s]"""
    rotor_speeds: Vec4
    """realised rotor speeds w_1..w_4 [rad/s]"""


class Reference(NamedTuple):
    """The reference of every channel at one instant, in CHANNELS order (phi, theta, psi, z).

    Angles in rad, z in m; `rate` and `accel` are the first and second time derivatives.
    """

    value: Vec4
    rate: Vec4
    accel: Vec4


class Disturbance(NamedTuple):
    """A physical push in SI units: body-frame torques and a world-frame z force
    (docs/scenarios.md#disturbances), and the wind the translational drag sees.

    torque_body: (tau_x, tau_y, tau_z) [N m] about the body axes (channels phi, theta, psi).
    force_z: [N] along the world z axis (channel z).
    wind: the air's velocity [m/s, world frame] (docs/model.md#wind); still air by default.
    """

    torque_body: Vec3
    force_z: float
    wind: Vec3 = (0.0, 0.0, 0.0)


NO_DISTURBANCE = Disturbance((0.0, 0.0, 0.0), 0.0)
