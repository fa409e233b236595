"""Vehicle variants for many cases: btsmc/variants.py's `make_variant`, with the base model's
parse, compile and read-back done once per model file instead of once per case.

`make_variant` parses the MJCF, compiles it, reads its vehicle back, then edits the spec and
compiles again: about half of a case's set-up is the base part, the same for every case of a
sweep. `variant` keeps, per model file, the parsed spec (copied for each case), the base model
and its vehicle, and makes the same edits in the same order with the same arithmetic (the
target values come from btsmc/variants.py's own `targets`), so the compiled model and the
vehicle read back from it are the ones `make_variant` gives (tests/unit/test_batch.py holds the two
equal). A set of vehicle parameters other than the one written for here goes to `make_variant`.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from btsmc import variants
from btsmc.vehicle import BASE_BODY, ROTOR_BODIES, Vehicle, vehicle_from_model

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
    frame = spec.body(BASE_BODY)
    if frame is None:
        raise variants.VariantError(f"the model has no body {BASE_BODY!r}")
    frame_id = base_model.body(BASE_BODY).id
    rotor_mass = sum(float(base_model.body(b).mass[0]) for b in ROTOR_BODIES)
    frame_mass = float(want["mass_kg"]) - rotor_mass  # type: ignore[arg-type]
    if frame_mass <= 0.0:
        raise variants.VariantError(f"a total mass of {want['mass_kg']!r} kg leaves the frame none")
    rotor_share = np.array(base.inertia_kgm2) - base_model.body_inertia[frame_id]
    frame_inertia = np.array(want["inertia_kgm2"]) - rotor_share
    a, b, c = frame_inertia
    if min(frame_inertia) <= 0.0 or a + b < c or a + c < b or b + c < a:
        raise variants.VariantError(
            f"inertia {tuple(round(float(j), 9) for j in want['inertia_kgm2'])} kg m^2 "  # type: ignore[attr-defined]
            "is not physical (each axis positive, and no axis more than the sum of the others)"
        )
    frame.explicitinertial = True
    frame.mass = frame_mass
    frame.inertia = frame_inertia.tolist()
    for name, key in (("K_fd", "translational_drag_scale"), ("K_fa", "rotational_drag_scale")):
        numeric = spec.numeric(name)
        if numeric is None:
            raise variants.VariantError(f"the model has no <custom><numeric name={name!r}>")
        numeric.data = [float(x) * float(want[key]) for x in numeric.data]  # type: ignore[arg-type]
    try:
        model = spec.compile()
    except ValueError as exc:
        raise variants.VariantError(f"MuJoCo rejects the variant: {exc}") from None
    return variants.VehicleVariant(model, vehicle_from_model(model, model_path))


def _copy(model: Any) -> Any:
    import copy

    return copy.copy(model)
