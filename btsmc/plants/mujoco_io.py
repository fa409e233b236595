"""What the MuJoCo plant writes into MjData before each step, as a plain function over buffers
and floats (docs/model.md#mujoco-plant).

btsmc/plants/mujoco_plant.py's MujocoPlant calls them on its own MjData; the batch's compiled
loop around `mujoco.batch.Batch` (btsmc/batch/mujoco_laws.py) compiles this very source on the
batch's rows: it is registered with numba (`register_jitable`, which returns the function
unchanged). After the step both read the attitude with btsmc/rotations.py's `euler_state`.

`write_inputs`: the rotor actuators take w_i^2 (gear (0, 0, K_P, 0, 0, +-C_d):
thrust and yaw reaction), the spin servos the signed rotor speed, and the free joint's DOFs the
drag and the disturbance as generalised forces (translational DOFs: world-frame forces,
rotational DOFs: body-frame torques):

  translational drag, Eq. 5: F = -diag(K_fd) (p' - w)   (world frame; w the wind,
                                                         docs/model.md#wind)
  rotational friction, Eq. 8: tau = -diag(K_fa) Omega o |Omega|        (body rates)
"""

from __future__ import annotations

import math
from typing import Any

from numba.extending import register_jitable

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


@register_jitable
def write_inputs(
    ctrl: Any,
    qfrc: Any,
    dof0: int,
    spin: Vec4,
    acting: Vec4,
    kfd: Vec3,
    kfa: Vec3,
    velocity: Vec3,
    pqr: Vec3,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
) -> None:
    """Set one vehicle's inputs for the next step.

    ctrl: (8,) the actuators' controls: rotor1..4 get `acting`, the w_i^2 [rad^2/s^2] acting
        over the step, spin1..4 the rotor speed [rad/s] signed by `spin` (+-1: each rotor's
        spin direction about +z), 0 where w_i^2 <= 0.
    qfrc: qfrc_applied; dof0 the free joint's first DOF; slots dof0..dof0+5 get the drag of
        airspeed `velocity` - `wind` [m/s] (world) with K_fd [N s/m] plus the z force [N], and
        the friction of the body rates `pqr` [rad/s] with K_fa [N m/(rad/s)^2] plus the body
        torque [N m]. wind (0, 0, 0): the drag of `velocity`, to the bit.
    """
    w1, w2, w3, w4 = acting
    ctrl[0] = w1
    ctrl[1] = w2
    ctrl[2] = w3
    ctrl[3] = w4
    ctrl[4] = spin[0] * math.sqrt(w1) if w1 > 0.0 else 0.0
    ctrl[5] = spin[1] * math.sqrt(w2) if w2 > 0.0 else 0.0
    ctrl[6] = spin[2] * math.sqrt(w3) if w3 > 0.0 else 0.0
    ctrl[7] = spin[3] * math.sqrt(w4) if w4 > 0.0 else 0.0
    p, q, r = pqr
    qfrc[dof0] = -kfd[0] * (velocity[0] - wind[0])
    qfrc[dof0 + 1] = -kfd[1] * (velocity[1] - wind[1])
    qfrc[dof0 + 2] = -kfd[2] * (velocity[2] - wind[2]) + force_z
    qfrc[dof0 + 3] = -kfa[0] * p * abs(p) + torque[0]
    qfrc[dof0 + 4] = -kfa[1] * q * abs(q) + torque[1]
    qfrc[dof0 + 5] = -kfa[2] * r * abs(r) + torque[2]
