"""The MuJoCo plant: rigid-body physics of the MJCF quadrotor (docs/model.md#mujoco-plant,
docs/model.md#the-mjcf-vehicle).

Thrust and yaw reaction torque come from the rotor actuators (control w_i^2, gear
(0, 0, K_P, 0, 0, +-C_d)); the spinning rotor bodies give the gyroscopic and spin-up torques.
A rotor's w_i^2 follows its command with the first-order lag of the vehicle's
motor_time_constant_s (btsmc/plants/rotors.py; the updated value acts over the step); `ideal`
actuation and a time constant of 0 apply the command at once. Drag is applied each step as
generalised forces on the free joint (Eq. 5 and Eq. 8: btsmc/plants/mujoco_io.py, the same
source the batch compiles). The rotational friction uses the signed quadratic form on body rates; the analytic plant keeps
the paper's -K_fa x'^2 on Euler rates (docs/analytic-vs-mujoco.md lists the differences).
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from btsmc.health import WarningWatch
from btsmc.plants.base import InitialState
from btsmc.plants.integrators import set_mujoco_integrator
from btsmc.plants.mujoco_io import write_inputs
from btsmc.plants.rotors import lagged
from btsmc.rotations import body_from_euler_rates, euler_state, quat_from_euler
from btsmc.state import Disturbance, State, Vec4
from btsmc.vehicle import (
    BASE_BODY,
    ROTOR_ACTUATORS,
    SPIN_ACTUATORS,
    load_model,
    motor_lag_factor,
    vehicle_from_model,
)


class MujocoPlant:
    """MuJoCo physics behind the Plant interface.

    Args:
        model: a compiled quadrotor MJCF (see models/quadrotor.xml for the names it needs).
        timestep_s: the physics step [s]; overrides the model's <option timestep>.
        ideal: `ideal` actuation (docs/model.md#actuation): the rotor actuators' ctrlrange is
            lifted so that any w_i^2, negative included, acts, and (u1..u4) are realised exactly.
        spin_rotors: keyword only; False holds the rotor bodies at rest relative to the frame
            (the spin servos' gain is zeroed, so they only brake), which removes the gyroscopic
            and spin-up torques while keeping the inertia (docs/analytic-vs-mujoco.md).
        integrator: keyword only; the scenario's `integrator:` mapped onto model.opt.integrator
            (btsmc/plants/integrators.py); None keeps the MJCF's own.
    """

    name = "mujoco"

    def __init__(
        self,
        model: mujoco.MjModel,
        timestep_s: float,
        ideal: bool = False,
        *,
        spin_rotors: bool = True,
        integrator: str | None = None,
    ) -> None:
        self.model = model
        self.vehicle = vehicle_from_model(model, Path("<compiled>"))
        model.opt.timestep = timestep_s
        set_mujoco_integrator(model, integrator)  # None: the MJCF's own <option integrator>
        self.timestep_s = timestep_s
        self.ideal = ideal
        # the rotors' first-order lag on w^2 (vehicle.motor_time_constant_s); none under `ideal`
        self._lag = (
            1.0 if ideal else motor_lag_factor(self.vehicle.motor_time_constant_s, timestep_s)
        )
        self._lagged = self._lag < 1.0
        self._acting: Vec4 = (0.0, 0.0, 0.0, 0.0)  # w_i^2 acting [rad^2/s^2], behind the command
        self._rotor_ids = [model.actuator(n).id for n in ROTOR_ACTUATORS]
        self._spin_ids = [model.actuator(n).id for n in SPIN_ACTUATORS]
        if self._rotor_ids != [0, 1, 2, 3] or self._spin_ids != [4, 5, 6, 7]:
            raise ValueError("the model's actuators must be rotor1..rotor4 then spin1..spin4")
        if ideal:
            for i in self._rotor_ids:
                model.actuator_ctrllimited[i] = 0
        self.spin_rotors = spin_rotors
        if not spin_rotors:  # velocity servo force = gain * ctrl + bias: keep only the brake
            for i in self._spin_ids:
                model.actuator_gainprm[i, 0] = 0.0
        joint = model.body(BASE_BODY).jntadr[0]
        if model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"the body {BASE_BODY!r} must have a free joint")
        self._qpos0 = int(model.jnt_qposadr[joint])
        self._dof0 = int(model.jnt_dofadr[joint])
        self._spin_dofs = [int(model.jnt_dofadr[model.joint(f"spin{i}").id]) for i in range(1, 5)]
        # spin direction about +z: the yaw reaction opposes the spin (docs/model.md#rotor-layout)
        self._spin_dir = tuple(-s for s in self.vehicle.yaw_signs)
        self._kfd = self.vehicle.translational_drag
        self._kfa = self.vehicle.rotational_drag
        self.data = mujoco.MjData(model)
        # views into MjData's buffers, made once (they stay valid: MjData never reallocates)
        d = self.data
        self._ctrl = memoryview(d.ctrl)  # item writes through a memoryview: the cheapest
        self._qfrc = memoryview(d.qfrc_applied)
        self._qpos7 = d.qpos[self._qpos0 : self._qpos0 + 7]
        self._qvel = d.qvel
        self._warnings = WarningWatch(model, self.data)
        self._psi = 0.0
        self._state: State | None = None

    @classmethod
    def from_path(cls, path: str, timestep_s: float, ideal: bool = False) -> MujocoPlant:
        return cls(load_model(path), timestep_s, ideal)

    def reset(self, initial: InitialState, rotor_speeds: Vec4) -> State:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        x, y, z, w = quat_from_euler(initial.phi, initial.theta, initial.psi)
        q0, v0 = self._qpos0, self._dof0
        d.qpos[q0 : q0 + 3] = (0.0, 0.0, initial.z)
        d.qpos[q0 + 3 : q0 + 7] = (w, x, y, z)
        pqr = body_from_euler_rates(
            initial.phi, initial.theta, initial.phi_rate, initial.theta_rate, initial.psi_rate
        )
        d.qvel[v0 : v0 + 3] = (0.0, 0.0, initial.z_rate)
        d.qvel[v0 + 3 : v0 + 6] = pqr
        for i, (dof, sgn) in enumerate(zip(self._spin_dofs, self._spin_dir, strict=True)):
            d.qvel[dof] = sgn * rotor_speeds[i] if self.spin_rotors else 0.0
            d.ctrl[self._spin_ids[i]] = sgn * rotor_speeds[i]
        w1, w2, w3, w4 = rotor_speeds
        self._acting = (w1 * w1, w2 * w2, w3 * w3, w4 * w4)
        mujoco.mj_forward(m, d)
        self._warnings.reset()  # mj_resetData cleared the counters
        self._psi = initial.psi
        self._state = self._read()
        return self._state

    def step(self, omega_sq: Vec4, disturbance: Disturbance) -> State:
        d = self.data
        acting = omega_sq
        if self._lagged:  # the rotors' speed lag: each w_i^2 closes a share k of its gap
            acting = self._acting = lagged(self._lag, self._acting, omega_sq)
        st = self._state
        assert st is not None
        write_inputs(
            self._ctrl, self._qfrc, self._dof0, self._spin_dir, acting, self._kfd, self._kfa,
            st.velocity, st.body_rates, disturbance.torque_body, disturbance.force_z,
            disturbance.wind,
        )  # fmt: skip
        mujoco.mj_step(self.model, d)
        if self._warnings.pending():  # MuJoCo warned somewhere: btsmc/health.py
            self._warnings.check(st.t + self.timestep_s)
        self._state = self._read()
        return self._state

    @property
    def state(self) -> State:
        assert self._state is not None, "reset() first"
        return self._state

    def _read(self) -> State:
        px, py, pz, qw, qx, qy, qz = self._qpos7.tolist()
        qv = self._qvel.tolist()
        v0 = self._dof0
        vx, vy, vz, p, q, r = qv[v0 : v0 + 6]
        phi, theta, psi, dphi, dtheta, dpsi = euler_state(qx, qy, qz, qw, p, q, r, self._psi)
        self._psi = psi
        sd = self._spin_dofs
        # positional, in State's field order (t, phi, theta, psi, their rates, z, z_rate,
        # position, velocity, quat_xyzw, body_rates, rotor_speeds): faster than keywords
        return State(
            self.data.time,
            phi,
            theta,
            psi,
            dphi,
            dtheta,
            dpsi,
            pz,
            vz,
            (px, py, pz),
            (vx, vy, vz),
            (qx, qy, qz, qw),
            (p, q, r),
            (abs(qv[sd[0]]), abs(qv[sd[1]]), abs(qv[sd[2]]), abs(qv[sd[3]])),
        )
