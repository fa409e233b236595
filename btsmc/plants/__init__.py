"""The two plants behind one interface: MuJoCo rigid-body physics and the paper's Eq. 13."""

from __future__ import annotations

from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState, Plant
from btsmc.plants.mujoco_plant import MujocoPlant

PLANTS = ("mujoco", "analytic")

__all__ = ["PLANTS", "AnalyticPlant", "InitialState", "MujocoPlant", "Plant", "make_plant"]


def make_plant(
    name: str, model_path: str, timestep_s: float, ideal: bool, *, model: object | None = None
) -> Plant:
    """A plant by name ('mujoco' or 'analytic') for the MJCF at `model_path`.

    `model`: an already compiled MjModel to use instead of loading `model_path` (a sweep's
    edited vehicle); the plant takes it over (the MuJoCo plant sets its time step).
    """
    from btsmc.vehicle import load_model, vehicle_from_model

    model = load_model(model_path) if model is None else model
    if name == "mujoco":
        return MujocoPlant(model, timestep_s, ideal=ideal)
    if name == "analytic":
        from pathlib import Path

        # wiring: the rotors' lag under `rotors` actuation, as the MuJoCo plant has it
        return AnalyticPlant(
            vehicle_from_model(model, Path(model_path)), timestep_s, motor_lag=not ideal
        )
    raise ValueError(f"unknown plant {name!r} (expected one of: {', '.join(PLANTS)})")
