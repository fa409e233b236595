"""The two plants behind one interface: MuJoCo rigid-body physics and the paper's Eq. 13."""

from __future__ import annotations

from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState, Plant
from btsmc.plants.mujoco_plant import MujocoPlant

PLANTS = ("mujoco", "analytic")

__all__ = ["PLANTS", "AnalyticPlant", "InitialState", "MujocoPlant", "Plant", "make_plant"]


def make_plant(name: str, model_path: str, timestep_s: float, ideal: bool) -> Plant:
    """A plant by name ('mujoco' or 'analytic') for the MJCF at `model_path`."""
    from btsmc.vehicle import load_model, vehicle_from_model

    model = load_model(model_path)
    if name == "mujoco":
        return MujocoPlant(model, timestep_s, ideal=ideal)
    if name == "analytic":
        from pathlib import Path

        return AnalyticPlant(vehicle_from_model(model, Path(model_path)), timestep_s)
    raise ValueError(f"unknown plant {name!r} (expected one of: {', '.join(PLANTS)})")
