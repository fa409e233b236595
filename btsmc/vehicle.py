"""The vehicle's physical parameters, read from the MJCF and nothing else.

The MJCF (`models/quadrotor.xml`) is the single source of truth (docs/model.md#the-mjcf-vehicle).
This module reads it into a typed, unit-annotated value that the analytic plant, the mixer and the
controllers' nominal model share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from btsmc.data import data_root

if TYPE_CHECKING:  # imported where it is used: `btsmc --help` and `validate` need no MuJoCo
    import mujoco

PROJECT_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_MODEL = data_root() / "models" / "quadrotor.xml"
"""the bundled MJCF: the checkout's, or the installed package's copy (btsmc/data.py)"""

ROTOR_ACTUATORS = ("rotor1", "rotor2", "rotor3", "rotor4")
SPIN_ACTUATORS = ("spin1", "spin2", "spin3", "spin4")
ROTOR_BODIES = ("rotor1", "rotor2", "rotor3", "rotor4")
BASE_BODY = "base_link"
MOTOR_TIME_CONSTANT = "motor_time_constant_s"
"""the MJCF <custom><numeric> holding the rotors' first-order time constant [s]"""


@dataclass(frozen=True, slots=True)
class Vehicle:
    """Table 1 of the paper as the MJCF states it (docs/model.md#table-1-parameters).

    Attributes:
        mass_kg: total mass m [kg] (frame plus rotors).
        inertia_kgm2: composite principal inertia (J_x, J_y, J_z) [kg m^2] about the CoM.
        arm_length_m: rotor hub distance from the CoM, d [m].
        thrust_coeff: K_P [N/(rad/s)^2], F_i = K_P w_i^2 (Eq. 4).
        yaw_drag_coeff: C_d [N m/(rad/s)^2], tau_i = C_d w_i^2 (Eq. 7).
        yaw_signs: sign of each rotor's yaw reaction torque, (+1, -1, +1, -1) (Eq. 10 row 4).
        rotor_inertia_kgm2: J_r [kg m^2], each rotor's inertia about its spin axis (Eq. 9).
        translational_drag: (K_fdx, K_fdy, K_fdz) [N s/m] (Eq. 5).
        rotational_drag: (K_fax, K_fay, K_faz) [N m/(rad/s)^2] (Eq. 8).
        omega_max_rad_s: rotor speed limit w_max [rad/s].
        motor_time_constant_s: tau_m [s], the first-order lag of each rotor's w^2 behind its
            command under `rotors` actuation (0: instantaneous; a model without the field: 0).
        gravity_m_s2: g [m/s^2], from the model's <option gravity>.
        timestep_s: the model's own time step [s] (a scenario overrides it).
        model_path: the MJCF the values came from.
    """

    mass_kg: float
    inertia_kgm2: tuple[float, float, float]
    arm_length_m: float
    thrust_coeff: float
    yaw_drag_coeff: float
    yaw_signs: tuple[float, float, float, float]
    rotor_inertia_kgm2: float
    translational_drag: tuple[float, float, float]
    rotational_drag: tuple[float, float, float]
    omega_max_rad_s: float
    gravity_m_s2: float
    timestep_s: float
    model_path: Path
    motor_time_constant_s: float = 0.0

    @property
    def hover_speed_rad_s(self) -> float:
        """Rotor speed that holds the weight, sqrt(m g / (4 K_P)) [rad/s]."""
        return float(np.sqrt(self.mass_kg * self.gravity_m_s2 / (4.0 * self.thrust_coeff)))

    def as_dict(self) -> dict[str, object]:
        """Plain-typed values, for logs and reports."""
        return {
            "mass_kg": self.mass_kg,
            "inertia_kgm2": list(self.inertia_kgm2),
            "arm_length_m": self.arm_length_m,
            "thrust_coeff_N_per_rad2s2": self.thrust_coeff,
            "yaw_drag_coeff_Nm_per_rad2s2": self.yaw_drag_coeff,
            "rotor_inertia_kgm2": self.rotor_inertia_kgm2,
            "translational_drag_Ns_per_m": list(self.translational_drag),
            "rotational_drag_Nm_per_rad2s2": list(self.rotational_drag),
            "omega_max_rad_s": self.omega_max_rad_s,
            "gravity_m_s2": self.gravity_m_s2,
            "motor_time_constant_s": self.motor_time_constant_s,
            "model_path": str(self.model_path),
        }


def _numeric(model: mujoco.MjModel, name: str) -> np.ndarray:
    try:
        return np.array(model.numeric(name).data, dtype=float)
    except KeyError as exc:
        raise ValueError(f"the model has no <custom><numeric name={name!r}>") from exc


def motor_lag_factor(time_constant_s: float, timestep_s: float) -> float:
    """1 - exp(-h / tau_m): the share of the gap between command and w^2 that one time step h
    closes (the exact discrete first-order lag under a held command); 1.0 for tau_m = 0."""
    if time_constant_s <= 0.0:
        return 1.0
    return -math.expm1(-timestep_s / time_constant_s)


def _triple(values: np.ndarray, name: str) -> tuple[float, float, float]:
    if values.shape != (3,):
        raise ValueError(f"<custom><numeric name={name!r}> must hold 3 numbers, not {values.size}")
    return (float(values[0]), float(values[1]), float(values[2]))


def _composite_inertia(model: mujoco.MjModel, data: mujoco.MjData, root: int) -> np.ndarray:
    """Inertia tensor [kg m^2] of the subtree at `root` about its CoM, in the root body's frame."""
    com = data.subtree_com[root]
    rot_root = data.xmat[root].reshape(3, 3)
    total = np.zeros((3, 3))
    for body in range(model.nbody):
        ancestor = body
        while ancestor not in (0, root):
            ancestor = model.body_parentid[ancestor]
        if ancestor != root:
            continue
        rot = data.ximat[body].reshape(3, 3)
        inertia_world = rot @ np.diag(model.body_inertia[body]) @ rot.T
        r = data.xipos[body] - com
        total += inertia_world + model.body_mass[body] * (r @ r * np.eye(3) - np.outer(r, r))
    return rot_root.T @ total @ rot_root


def vehicle_from_model(model: mujoco.MjModel, model_path: Path) -> Vehicle:
    """Read every vehicle parameter from a compiled MJCF model."""
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    base = model.body(BASE_BODY).id
    inertia = _composite_inertia(model, data, base)
    gears = np.array([model.actuator(name).gear for name in ROTOR_ACTUATORS])
    sites = [model.site(f"thrust{i}").pos for i in range(1, 5)]
    arm = float(np.mean([np.hypot(p[0], p[1]) for p in sites]))
    thrust = float(np.mean(gears[:, 2]))
    yaw = float(np.mean(np.abs(gears[:, 5])))
    rotor_j = float(np.mean([model.body(b).inertia[2] for b in ROTOR_BODIES]))
    return Vehicle(
        mass_kg=float(model.body_subtreemass[base]),
        inertia_kgm2=(float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2])),
        arm_length_m=arm,
        thrust_coeff=thrust,
        yaw_drag_coeff=yaw,
        yaw_signs=tuple(float(np.sign(g)) for g in gears[:, 5]),  # type: ignore[arg-type]
        rotor_inertia_kgm2=rotor_j,
        translational_drag=_triple(_numeric(model, "K_fd"), "K_fd"),
        rotational_drag=_triple(_numeric(model, "K_fa"), "K_fa"),
        omega_max_rad_s=float(_numeric(model, "omega_max")[0]),
        gravity_m_s2=float(-model.opt.gravity[2]),
        timestep_s=float(model.opt.timestep),
        model_path=model_path,
        motor_time_constant_s=_motor_time_constant(model),
    )


def _motor_time_constant(model: mujoco.MjModel) -> float:
    """<custom><numeric name="motor_time_constant_s"> [s], 0 when the model has none."""
    try:
        values = np.array(model.numeric(MOTOR_TIME_CONSTANT).data, dtype=float)
    except KeyError:
        return 0.0
    if values.shape != (1,) or not np.isfinite(values[0]) or values[0] < 0.0:
        raise ValueError(
            f"<custom><numeric name={MOTOR_TIME_CONSTANT!r}> must be one number >= 0 [s], "
            f"not {values.tolist()}"
        )
    return float(values[0])


def load_model(path: Path | str = DEFAULT_MODEL) -> mujoco.MjModel:
    """Compile an MJCF file; MuJoCo's own error passes through as ValueError."""
    import mujoco

    return mujoco.MjModel.from_xml_path(str(path))


def load_vehicle(path: Path | str = DEFAULT_MODEL) -> Vehicle:
    """The vehicle parameters of the MJCF at `path` (default: the bundled quadrotor)."""
    path = Path(path)
    return vehicle_from_model(load_model(path), path)
