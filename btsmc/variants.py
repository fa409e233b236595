"""Vehicle variants: the MJCF with its mass, inertia or drag changed, edited in memory (MjSpec).

The MJCF stays the single source of truth (docs/model.md#the-mjcf-vehicle): a variant is the bundled
(or the scenario's) model, loaded as a `mujoco.MjSpec`, edited, and compiled. Both plants fly the
compiled model, and the analytic plant reads its values back with `vehicle_from_model`, so the two
see identical numbers.

Parameters (`VEHICLE_PARAMETERS`), all multiplicative on the file's value unless absolute:

  mass_kg                    total vehicle mass m [kg] (absolute)
  mass_scale                 factor on m
  inertia_{x,y,z}_kgm2       composite principal inertia J_x, J_y, J_z [kg m^2] (absolute)
  inertia_scale              factor on J_x, J_y and J_z
  inertia_{x,y,z}_scale      factor on one axis
  drag_scale                 factor on K_fd and K_fa (Eq. 5 and 8)
  translational_drag_scale   factor on K_fd [N s/m]
  rotational_drag_scale      factor on K_fa [N m/(rad/s)^2]
  motor_time_constant_s      the rotors' first-order time constant tau_m [s] (absolute, >= 0;
                             0: instantaneous), <custom><numeric name="motor_time_constant_s">

The composite inertia: the frame body carries Table 1 minus the rotor discs (models/quadrotor.xml
header), so a target composite J is reached by giving the frame J minus the rotors' share
(J_composite - J_frame of the file, per axis). Mass: the frame carries the total minus the rotors'
(negligible) mass; the CoM stays at the frame origin, so a mass change leaves J as it was.

`cached_variant` gives what `make_variant` gives, with the base model's parse, compile and
read-back done once per model file (about half of a case's set-up, the same for every case of a
sweep): the parsed spec is copied for each case and edited in the same order, so the compiled
model and the vehicle read back are the same (tests/unit/test_batch.py holds the two equal).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from btsmc.errors import BtsmcError
from btsmc.vehicle import (
    BASE_BODY,
    MOTOR_TIME_CONSTANT,
    ROTOR_BODIES,
    Vehicle,
    vehicle_from_model,
)

AXES = ("x", "y", "z")
VEHICLE_PARAMETERS: tuple[str, ...] = (
    "mass_kg",
    "mass_scale",
    "inertia_x_kgm2",
    "inertia_y_kgm2",
    "inertia_z_kgm2",
    "inertia_scale",
    "inertia_x_scale",
    "inertia_y_scale",
    "inertia_z_scale",
    "drag_scale",
    "translational_drag_scale",
    "rotational_drag_scale",
    "motor_time_constant_s",
)
NON_NEGATIVE = frozenset({"motor_time_constant_s"})
"""the parameters that may be 0"""


class VariantError(BtsmcError, ValueError):
    """A vehicle change that cannot be applied (unknown name, not positive, not physical)."""


@dataclass(frozen=True)
class VehicleVariant:
    """The compiled model of a variant and the vehicle values read back from it."""

    model: mujoco.MjModel
    vehicle: Vehicle


def check_changes(changes: Mapping[str, float]) -> None:
    """Raise VariantError for an unknown name or a value that is not a positive finite number."""
    for name, value in changes.items():
        if name not in VEHICLE_PARAMETERS:
            raise VariantError(
                f"unknown vehicle parameter {name!r} (expected one of: "
                f"{', '.join(VEHICLE_PARAMETERS)})"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise VariantError(f"vehicle.{name} must be a number, not {value!r}")
        if name in NON_NEGATIVE:
            if not math.isfinite(value) or value < 0.0:
                raise VariantError(f"vehicle.{name} must be a finite number >= 0, not {value!r}")
        elif not math.isfinite(value) or value <= 0.0:
            raise VariantError(f"vehicle.{name} must be a positive finite number, not {value!r}")


def targets(base: Vehicle, changes: Mapping[str, float]) -> dict[str, object]:
    """The variant's total mass [kg], composite inertia [kg m^2] and drag factors."""
    check_changes(changes)
    mass = float(changes.get("mass_kg", base.mass_kg)) * float(changes.get("mass_scale", 1.0))
    inertia = []
    for i, axis in enumerate(AXES):
        j = float(changes.get(f"inertia_{axis}_kgm2", base.inertia_kgm2[i]))
        j *= float(changes.get("inertia_scale", 1.0)) * float(
            changes.get(f"inertia_{axis}_scale", 1.0)
        )
        inertia.append(j)
    drag = float(changes.get("drag_scale", 1.0))
    return {
        "mass_kg": mass,
        "inertia_kgm2": tuple(inertia),
        "translational_drag_scale": drag * float(changes.get("translational_drag_scale", 1.0)),
        "rotational_drag_scale": drag * float(changes.get("rotational_drag_scale", 1.0)),
    }


def make_variant(model_path: Path | str, changes: Mapping[str, float]) -> VehicleVariant:
    """Compile the MJCF at `model_path` with `changes` applied (see the module docstring)."""
    model_path = Path(model_path)
    spec = mujoco.MjSpec.from_file(str(model_path))
    base_model = spec.compile()
    base = vehicle_from_model(base_model, model_path)
    if not changes:
        return VehicleVariant(base_model, base)
    return _apply(spec, base_model, base, model_path, changes)


@lru_cache(maxsize=8)
def _base(model_path: str) -> tuple[mujoco.MjSpec, mujoco.MjModel, Vehicle]:
    spec = mujoco.MjSpec.from_file(model_path)
    model = spec.compile()
    return spec, model, vehicle_from_model(model, Path(model_path))


def cached_variant(model_path: Path | str, changes: Mapping[str, float]) -> VehicleVariant:
    """`make_variant(model_path, changes)`, from the cached base (see the module docstring);
    the model returned is the caller's own (a copy, or a fresh compile)."""
    model_path = Path(model_path)
    template, base_model, base = _base(str(model_path))
    if not changes:
        return VehicleVariant(copy.copy(base_model), base)
    return _apply(template.copy(), base_model, base, model_path, changes)


def _apply(
    spec: mujoco.MjSpec,
    base_model: mujoco.MjModel,
    base: Vehicle,
    model_path: Path,
    changes: Mapping[str, float],
) -> VehicleVariant:
    """Edit `spec` (the base model's) with `changes` and compile it."""
    want = targets(base, changes)
    if set(changes) - NON_NEGATIVE:  # the body: mass, inertia, drag
        _edit_body(spec, base_model, base, want)
    if "motor_time_constant_s" in changes:
        tau = [float(changes["motor_time_constant_s"])]
        numeric = spec.numeric(MOTOR_TIME_CONSTANT)
        if numeric is None:
            spec.add_numeric(name=MOTOR_TIME_CONSTANT, data=tau)
        else:
            numeric.data = tau
    try:
        model = spec.compile()
    except ValueError as exc:
        raise VariantError(f"MuJoCo rejects the variant: {exc}") from None
    return VehicleVariant(model, vehicle_from_model(model, model_path))


def _edit_body(
    spec: mujoco.MjSpec, base_model: mujoco.MjModel, base: Vehicle, want: Mapping[str, object]
) -> None:
    """The frame's mass and inertia and the drag coefficients of `targets` (module docstring)."""
    frame = spec.body(BASE_BODY)
    if frame is None:
        raise VariantError(f"the model has no body {BASE_BODY!r}")
    frame_id = base_model.body(BASE_BODY).id
    rotor_mass = sum(float(base_model.body(b).mass[0]) for b in ROTOR_BODIES)
    frame_mass = float(want["mass_kg"]) - rotor_mass  # type: ignore[arg-type]
    if frame_mass <= 0.0:
        raise VariantError(f"a total mass of {want['mass_kg']!r} kg leaves the frame none")
    rotor_share = np.array(base.inertia_kgm2) - base_model.body_inertia[frame_id]
    frame_inertia = np.array(want["inertia_kgm2"]) - rotor_share
    a, b, c = frame_inertia
    if min(frame_inertia) <= 0.0 or a + b < c or a + c < b or b + c < a:
        raise VariantError(
            f"inertia {tuple(round(float(j), 9) for j in want['inertia_kgm2'])} kg m^2 "  # type: ignore[attr-defined]
            "is not physical (each axis positive, and no axis more than the sum of the others)"
        )
    frame.explicitinertial = True
    frame.mass = frame_mass
    frame.inertia = frame_inertia.tolist()
    for name, key in (("K_fd", "translational_drag_scale"), ("K_fa", "rotational_drag_scale")):
        numeric = spec.numeric(name)
        if numeric is None:
            raise VariantError(f"the model has no <custom><numeric name={name!r}>")
        numeric.data = [float(x) * float(want[key]) for x in numeric.data]  # type: ignore[arg-type]
