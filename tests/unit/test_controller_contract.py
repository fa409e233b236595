"""The controller contract, held over every registered controller (btsmc.registry.CONTROLLERS).

A controller is built from (params, model, control_period_s), maps (t, state, ref) to four finite
numbers (u1..u4), exposes diagnostics that match their names, and after reset() repeats itself.
"""

from __future__ import annotations

import math

import pytest

from btsmc.controllers import CONTROLLERS, make_controller
from btsmc.registry import UnknownName
from btsmc.vehicle import Vehicle
from tests.helpers import CONTRACT_DT, CONTRACT_REF, contract_state


def test_the_built_ins_are_registered_in_order() -> None:
    assert CONTROLLERS.names()[:3] == ("btsmc", "smc", "pid")
    with pytest.raises(UnknownName, match="expected one of: btsmc, smc, pid"):
        CONTROLLERS.get("lqr")


@pytest.mark.parametrize("name", CONTROLLERS.names())
def test_contract(name: str, vehicle: Vehicle) -> None:
    cls = CONTROLLERS[name]
    params = cls.Params()
    controller = make_controller(name, params, vehicle, CONTRACT_DT)
    assert controller.params is params and controller.dt == CONTRACT_DT
    assert controller.model.mass == pytest.approx(vehicle.mass_kg)
    assert len(controller.diagnostics) == len(controller.diagnostic_names)
    assert len(set(controller.diagnostic_names)) == len(controller.diagnostic_names)

    def fly() -> list[tuple[float, ...]]:
        controller.reset()
        out = []
        for k in range(50):
            u = controller(k * CONTRACT_DT, contract_state(k * CONTRACT_DT, 0.01 * k), CONTRACT_REF)
            assert len(u) == 4 and all(math.isfinite(v) for v in u), (k, u)
            assert all(math.isfinite(v) for v in controller.diagnostics)
            out.append(tuple(u))
        return out

    first = fly()
    assert first[0] != first[-1]  # it responds to the state
    assert fly() == first  # reset() clears every internal state
