"""BTSMC quadrotor testbed.

Adaptive terminal sliding mode control with an RBF network and a barrier-function switching gain
(Zhu, Long, Yuan, *Mathematics* 2025, 13(8), 1344), PID and SMC baselines, on MuJoCo rigid-body
physics and on the paper's analytic model (Eq. 12-13). Equations are reconstructed in SPEC.md.
"""

__version__ = "0.1.0"

CHANNELS: tuple[str, str, str, str] = ("phi", "theta", "psi", "z")
"""The controlled channels, in this order everywhere (SPEC.md B§0)."""

_PUBLIC = {
    "Controller": "btsmc.controllers.base",
    "ControllerParams": "btsmc.controllers.params",
    "Channels": "btsmc.controllers.params",
    "ModelCoefficients": "btsmc.dynamics",
    "State": "btsmc.state",
    "Reference": "btsmc.state",
}
"""the controller contract's names (docs/controllers.md), imported on first use: `from btsmc
import Controller, ControllerParams, State, Reference`"""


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
]
