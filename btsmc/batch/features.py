"""What the batch implements of the per-case loop, and a check that the loop has nothing more.

The batch compiles the loop's parts into its kernels (btsmc/batch/laws.py). A part of the
loop added later (a scenario field, a vehicle parameter, a controller parameter, a mixer or
plant option, a controller hook the loop calls) would be missing from the batch and its numbers
would silently differ. So the batch names here every feature it implements; `unknown_features()`
lists those of the running code base that it does not know, and while there are any the batch
flies every case on the per-case loop instead (slower, never wrong), and tests/unit/test_batch.py
fails to say that the batch needs porting.
"""

from __future__ import annotations

import dataclasses
import inspect
from functools import lru_cache


def _names(text: str) -> frozenset[str]:
    return frozenset(text.split())


SCENARIO_FIELDS = _names(
    "actuation control_period controller description disturbances duration initial_state limits "
    "log mixer model name plant references seed timestep version sensors estimator wind integrator"
)
VEHICLE_FIELDS = _names(
    "mass_kg inertia_kgm2 arm_length_m thrust_coeff yaw_drag_coeff yaw_signs rotor_inertia_kgm2 "
    "translational_drag rotational_drag omega_max_rad_s gravity_m_s2 timestep_s model_path "
    "motor_time_constant_s"
)
CONTROLLER_PARAMS = {
    "pid": _names("kd ki kp tuning yaw_convention"),
    "smc": _names("boundary_layer c k nominal_model switching tuning yaw_convention"),
    "btsmc": _names(
        "a b barrier_guard beta boundary_layer core eta gamma gravity_feedforward k kappa lam "
        "mu rbf_nodes rbf_span rbf_width rho sigma switching t_a tuning yaw_convention"
    ),
}
CONTROLLER_METHODS = frozenset({"input_gains", "reset", "realised", "_diagnostic_names"})
MIXER_OPTIONS = frozenset({"self", "vehicle", "yaw", "limits", "allocation"})


def _public_methods(cls: type) -> set[str]:
    return {k for k, v in vars(cls).items() if callable(v) and not k.startswith("__")}


@lru_cache(maxsize=1)
def unknown_features() -> tuple[str, ...]:
    """The loop's features the batch does not implement (empty when it implements them all)."""
    from btsmc.controllers import CONTROLLERS
    from btsmc.controllers.base import Controller
    from btsmc.mixer import Mixer
    from btsmc.scenario import ScenarioSpec
    from btsmc.vehicle import Vehicle

    out = [
        f"scenario field {f!r}" for f in sorted(set(ScenarioSpec.model_fields) - SCENARIO_FIELDS)
    ]
    fields = {f.name for f in dataclasses.fields(Vehicle)}
    out += [f"vehicle parameter {f!r}" for f in sorted(fields - VEHICLE_FIELDS)]
    for name, known in CONTROLLER_PARAMS.items():
        if name in CONTROLLERS:
            extra = set(CONTROLLERS[name].Params.model_fields) - known
            out += [f"{name} parameter {f!r}" for f in sorted(extra)]
    hooks = {m for m in _public_methods(Controller) if not m.startswith("_abc")}
    out += [f"controller hook {m!r}" for m in sorted(hooks - CONTROLLER_METHODS)]
    options = set(inspect.signature(Mixer.__init__).parameters) - MIXER_OPTIONS
    out += [f"mixer option {o!r}" for o in sorted(options)]
    return tuple(out)
