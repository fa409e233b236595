"""The two plants behind one interface: MuJoCo rigid-body physics and the paper's Eq. 13.

Both register a factory in `btsmc.registry.PLANTS`; `make_plant` is the one way to build a plant.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState, Plant
from btsmc.plants.integrators import checked
from btsmc.registry import PLANTS

if TYPE_CHECKING:
    from btsmc.plants.mujoco_plant import MujocoPlant
    from btsmc.scenario import Scenario


def __getattr__(name: str) -> Any:
    """`MujocoPlant`, imported on first use (MuJoCo is not needed to parse a command line)."""
    if name == "MujocoPlant":
        from btsmc.plants.mujoco_plant import MujocoPlant

        return MujocoPlant
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@PLANTS.add("mujoco")
def mujoco_plant(
    model: Any, model_path: Path, timestep_s: float, actuation: str, **options: Any
) -> Plant:
    """MuJoCo rigid-body physics of the MJCF (options: MujocoPlant's, e.g. spin_rotors)."""
    from btsmc.plants.mujoco_plant import MujocoPlant

    return MujocoPlant(model, timestep_s, ideal=actuation == "ideal", **options)


@PLANTS.add("analytic")
def analytic_plant(
    model: Any, model_path: Path, timestep_s: float, actuation: str, **options: Any
) -> Plant:
    """The paper's Eq. 12-13 with RK4 for the vehicle in the MJCF (options: AnalyticPlant's,
    e.g. gyro_sign, friction, euler_as_body_rates, integrator). The limits are the mixer's business; under
    `rotors` the rotors' speed lags as in the MuJoCo plant (docs/allocation.md)."""
    from btsmc.vehicle import vehicle_from_model

    options.setdefault("motor_lag", actuation == "rotors")
    return AnalyticPlant(vehicle_from_model(model, Path(model_path)), timestep_s, **options)


def make_plant(
    scenario: Scenario, *, name: str | None = None, model: Any = None, **options: Any
) -> Plant:
    """The plant `name` (default: the scenario's) for the scenario's model, time step and
    actuation, with the plant's keyword `options`.

    `model`: an already compiled MjModel to fly instead of the scenario's model file (a sweep's
    edited vehicle); the plant takes it over (the MuJoCo plant sets its time step).
    The scenario's `integrator:`, when it gives one, goes to the plant as its `integrator`
    option (btsmc/plants/integrators.py; InputError when that plant has no such scheme).
    """
    integrator = scenario.spec.integrator
    if integrator is not None and "integrator" not in options:
        where = str(scenario.path or scenario.name)
        checked(name or scenario.plant, integrator, where)
        options["integrator"] = integrator
    return plant_from_model(
        name or scenario.plant,
        scenario.model_path,
        scenario.timestep_s,
        scenario.actuation,
        model=model,
        **options,
    )


def plant_from_model(
    name: str,
    model_path: Path | str,
    timestep_s: float,
    actuation: str,
    *,
    model: Any = None,
    **options: Any,
) -> Plant:
    """The plant `name` for the MJCF at `model_path` (or the compiled `model`), without a
    scenario: what `make_plant` calls."""
    from btsmc.vehicle import load_model

    factory = PLANTS.get(name)
    compiled = load_model(model_path) if model is None else model
    return factory(compiled, Path(model_path), timestep_s, actuation, **options)  # type: ignore[return-value]


__all__ = [
    "PLANTS",
    "AnalyticPlant",
    "InitialState",
    "MujocoPlant",
    "Plant",
    "make_plant",
    "plant_from_model",
]
