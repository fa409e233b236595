"""BTSMC quadrotor testbed.

Adaptive terminal sliding mode control with an RBF network and a barrier-function switching gain
(Zhu, Long, Yuan, *Mathematics* 2025, 13(8), 1344), PID and SMC baselines, on MuJoCo rigid-body
physics and on the paper's analytic model (Eq. 12-13). The equations as implemented are in
docs/model.md (Eq. 1-14) and docs/btsmc.md (Eq. 17-27).
"""

__version__ = "0.1.0"

CHANNELS: tuple[str, str, str, str] = ("phi", "theta", "psi", "z")
"""The controlled channels, in this order everywhere (docs/model.md#symbols)."""

_PUBLIC = {
    "Controller": "btsmc.controllers.base",
    "ControllerParams": "btsmc.controllers.params",
    "Channels": "btsmc.controllers.params",
    "ModelCoefficients": "btsmc.dynamics",
    "State": "btsmc.state",
    "Reference": "btsmc.state",
    "bundled": "btsmc.data",
}
"""the controller contract's names (docs/controllers.md), imported on first use: `from btsmc
import Controller, ControllerParams, State, Reference`; and `btsmc.bundled(name)`, the path of a
bundled scenario from any directory (btsmc/data.py)"""


def __getattr__(name: str) -> object:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'btsmc' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)


__all__ = [
    "CHANNELS",
    "Channels",
    "Controller",
    "ControllerParams",
    "ModelCoefficients",
    "Reference",
    "State",
    "bundled",
]
