"""Vehicle variants for many cases: btsmc/variants.py's `make_variant`, with the base model's
parse, compile and read-back done once per model file instead of once per case.

`make_variant` parses the MJCF, compiles it, reads its vehicle back, then edits the spec and
compiles again: about half of a case's set-up is the base part, the same for every case of a
sweep. `variant` keeps, per model file, the parsed spec (copied for each case), the base model
and its vehicle, and makes the same edits in the same order (btsmc/variants.py's own `targets`
and `_edit_body`, then the motor time constant), so the compiled model and the vehicle read
back from it are the ones `make_variant` gives (tests/unit/test_batch.py holds the two
equal). A set of vehicle parameters other than the one written for here goes to `make_variant`.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import mujoco

from btsmc import variants
from btsmc.vehicle import Vehicle, vehicle_from_model

KNOWN_PARAMETERS = (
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


@lru_cache(maxsize=8)
def _base(model_path: str) -> tuple[mujoco.MjSpec, mujoco.MjModel, Vehicle]:
    spec = mujoco.MjSpec.from_file(model_path)
    model = spec.compile()
    return spec, model, vehicle_from_model(model, Path(model_path))


def variant(model_path: Path | str, changes: Mapping[str, float]) -> variants.VehicleVariant:
    """`make_variant(model_path, changes)`, from the cached base (see the module docstring)."""
    if tuple(variants.VEHICLE_PARAMETERS) != KNOWN_PARAMETERS:
        return variants.make_variant(model_path, changes)
    model_path = Path(model_path)
    template, base_model, base = _base(str(model_path))
    if not changes:
        return variants.VehicleVariant(_copy(base_model), base)
    want = variants.targets(base, changes)
    spec = template.copy()
    if set(changes) - variants.NON_NEGATIVE:  # the body: mass, inertia, drag
        variants._edit_body(spec, base_model, base, want)
    if "motor_time_constant_s" in changes:
        tau = [float(changes["motor_time_constant_s"])]
        numeric = spec.numeric(variants.MOTOR_TIME_CONSTANT)
        if numeric is None:
            spec.add_numeric(name=variants.MOTOR_TIME_CONSTANT, data=tau)
        else:
            numeric.data = tau
    try:
        model = spec.compile()
    except ValueError as exc:
        raise variants.VariantError(f"MuJoCo rejects the variant: {exc}") from None
    return variants.VehicleVariant(model, vehicle_from_model(model, model_path))


def _copy(model: Any) -> Any:
    import copy

    return copy.copy(model)
