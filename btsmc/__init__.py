"""BTSMC quadrotor testbed.

Adaptive terminal sliding mode control with an RBF network and a barrier-function switching gain
(Zhu, Long, Yuan, *Mathematics* 2025, 13(8), 1344), PID and SMC baselines, on MuJoCo rigid-body
physics and on the paper's analytic model (Eq. 12-13). The equations as implemented are in
docs/model.md (Eq. 1-14) and docs/btsmc.md (Eq. 17-27).

The front door:

    import btsmc
    result = btsmc.simulate(btsmc.load_scenario("scenarios/pid_step.yaml"))
    print(result.metrics["rmse"])
    many = btsmc.simulate_many("scenarios/sweeps/paper_step_mass.yaml")

Everything here is imported on first use, so `import btsmc` stays light.
"""

__version__ = "0.1.0"

CHANNELS: tuple[str, str, str, str] = ("phi", "theta", "psi", "z")
"""The controlled channels, in this order everywhere (docs/model.md#symbols)."""

_PUBLIC = {
    "load_scenario": "btsmc.simulation",
    "simulate": "btsmc.simulation",
    "simulate_many": "btsmc.many",
    "RunResult": "btsmc.loop",
    "BatchResult": "btsmc.batch.api",
    "Controller": "btsmc.controllers.base",
    "ControllerParams": "btsmc.controllers.params",
    "Channels": "btsmc.controllers.params",
    "ModelCoefficients": "btsmc.dynamics",
    "State": "btsmc.state",
    "Reference": "btsmc.state",
    "bundled": "btsmc.data",
}
"""the front door (`load_scenario`, `simulate`, `simulate_many` and their results), the
controller contract's names (docs/controllers.md) and `bundled(name)`, the path of a bundled
scenario from any directory (btsmc/data.py), imported on first use: `from btsmc import simulate,
bundled, Controller, ControllerParams, State, Reference`"""


def __getattr__(name: str) -> object:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'btsmc' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)


__all__ = [
    "CHANNELS",
    "BatchResult",
    "Channels",
    "Controller",
    "ControllerParams",
    "ModelCoefficients",
    "Reference",
    "RunResult",
    "State",
    "bundled",
    "load_scenario",
    "simulate",
    "simulate_many",
]
