"""The controllers, by name: `pid`, `smc`, `btsmc`. Each maps (t, state, reference) to (u1..u4)."""

from __future__ import annotations

from btsmc.controllers.base import Controller
from btsmc.controllers.btsmc import BTSMCController
from btsmc.controllers.params import ControllerParams
from btsmc.controllers.pid import PIDController
from btsmc.controllers.smc import SMCController
from btsmc.dynamics import ModelCoefficients
from btsmc.vehicle import Vehicle

CONTROLLERS: dict[str, type[Controller]] = {
    "pid": PIDController,
    "smc": SMCController,
    "btsmc": BTSMCController,
}

CONTROLLER_NAMES = ("btsmc", "smc", "pid")


def make_controller(
    name: str, params: ControllerParams, vehicle: Vehicle, control_period_s: float
) -> Controller:
    """A controller by name with validated `params`, its nominal model taken from `vehicle`."""
    cls = CONTROLLERS[name]
    model = ModelCoefficients.from_vehicle(vehicle, params.yaw_convention)
    return cls(params, model, control_period_s)


__all__ = ["CONTROLLERS", "CONTROLLER_NAMES", "Controller", "ControllerParams", "make_controller"]
