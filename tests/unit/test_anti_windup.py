"""Anti-windup: under sustained saturation the integrating states stay bounded."""

from __future__ import annotations

import numpy as np

from btsmc.controllers import make_controller
from btsmc.controllers.btsmc import BTSMCParams
from btsmc.controllers.btsmc_law import INTEGRAL, WEIGHTS
from btsmc.controllers.pid import PIDParams
from btsmc.state import Reference, State

ZERO3 = (0.0, 0.0, 0.0)
STATE = State(
    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, ZERO3, ZERO3, (0.0, 0.0, 0.0, 1.0), ZERO3,
    (34.0,) * 4,
)  # fmt: skip
# far from every reference: each channel asks for more than the rotors give
REF = Reference((0.5, 0.5, 0.5, 3.0), (0.0,) * 4, (0.0,) * 4)


def _saturate(controller, steps: int, feed_back: bool) -> None:
    for n in range(steps):
        u = controller(n * controller.dt, STATE, REF)
        if feed_back:  # the rotors realise only a tenth of each command
            controller.realised(tuple(0.1 * x for x in u))


def test_pid_integral_stops_winding(vehicle):
    free = make_controller("pid", PIDParams(), vehicle, 1e-3)
    held = make_controller("pid", PIDParams(), vehicle, 1e-3)
    free.reset(), held.reset()  # the contract: reset before the first call
    _saturate(free, 2000, feed_back=False)
    _saturate(held, 2000, feed_back=True)
    assert abs(free.diagnostics[0]) > 0.9  # 2 s of a 0.5 rad error: it winds
    assert max(abs(x) for x in held.diagnostics) < 1e-12  # it does not


def test_btsmc_states_stop_winding(vehicle):
    params = BTSMCParams()
    free = make_controller("btsmc", params, vehicle, 1e-3)
    held = make_controller("btsmc", params, vehicle, 1e-3)
    free.reset(), held.reset()
    _saturate(free, 2000, feed_back=False)
    _saturate(held, 2000, feed_back=True)
    nodes = params.rbf_nodes
    v_free = np.abs(free.memory[INTEGRAL : INTEGRAL + 4])
    v_held = np.abs(held.memory[INTEGRAL : INTEGRAL + 4])
    w_free = np.abs(free.memory[WEIGHTS : WEIGHTS + 4 * nodes]).max()
    w_held = np.abs(held.memory[WEIGHTS : WEIGHTS + 4 * nodes]).max()
    assert v_free.max() > 10.0 and v_held.max() < 0.05 * v_free.max()
    assert w_held < 0.2 * w_free
    # the pre-switch gain's clock stood still: varpi stays at varrho = 2
    gains = [held.diagnostics[i * 11 + 2] for i in range(4)]
    assert max(gains) < 2.0 + 1e-9 < min(free.diagnostics[i * 11 + 2] for i in range(4))


def test_without_saturation_nothing_changes(vehicle):
    """realised() is only called when the mixer gave something up; a call saying every channel
    got what it asked changes no state."""
    a = make_controller("btsmc", BTSMCParams(), vehicle, 1e-3)
    b = make_controller("btsmc", BTSMCParams(), vehicle, 1e-3)
    a.reset(), b.reset()
    small = Reference((0.01, 0.0, 0.0, 0.0), (0.0,) * 4, (0.0,) * 4)
    for n in range(100):
        ua = a(n * 1e-3, STATE, small)
        ub = b(n * 1e-3, STATE, small)
        b.realised(ub)
        assert ua == ub
    assert np.array_equal(a.memory, b.memory)
