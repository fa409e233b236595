"""The controllers, by name: `btsmc`, `smc`, `pid`. Each maps (t, state, reference) to (u1..u4).

The built-ins register themselves here in `btsmc.registry.CONTROLLERS`; `resolve_controller` is
the one place a scenario's `controller.type` becomes a class.
"""

from __future__ import annotations

from btsmc.controllers.base import Controller
from btsmc.controllers.btsmc import BTSMCController
from btsmc.controllers.params import ControllerParams
from btsmc.controllers.pid import PIDController
from btsmc.controllers.smc import SMCController
from btsmc.dynamics import ModelCoefficients
from btsmc.registry import CONTROLLERS
from btsmc.vehicle import Vehicle

CONTROLLERS.add("btsmc")(BTSMCController)
CONTROLLERS.add("smc")(SMCController)
CONTROLLERS.add("pid")(PIDController)


def resolve_controller(name: str) -> type[Controller]:
    """The controller class a scenario's `controller.type` names: a built-in, an entry point or
    `package.module:ClassName` (btsmc/controllers/discovery.py; KeyError lists the choices)."""
    from btsmc.controllers.discovery import resolve

    return resolve(name)


def make_controller(
    name: str, params: ControllerParams, vehicle: Vehicle, control_period_s: float
) -> Controller:
    """A controller by name with validated `params`, its nominal model taken from `vehicle`."""
    cls = resolve_controller(name)
    model = ModelCoefficients.from_vehicle(vehicle, params.yaw_convention)
    return cls(params, model, control_period_s)


__all__ = ["CONTROLLERS", "Controller", "ControllerParams", "make_controller", "resolve_controller"]
