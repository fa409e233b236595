"""The controller interface (docs/architecture.md): reset, then __call__(t, state, ref) -> (u1..u4).

A controller maps the state and the reference to the paper's inputs (u1, u2, u3, u4): total
thrust [N], the differential forces u2, u3 [N] (torques d u2, d u3) and the yaw command u4
(docs/model.md#mixer-eq-10-11, docs/model.md#yaw-conventions). It holds its own integrator and
adaptive states, and exposes its per-step internals as `diagnostics`, a list of floats in the
order of `diagnostic_names`, overwritten on every call (no allocation per step), which the
recorders log.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import ClassVar

from btsmc.controllers.params import ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.mixer import GIVEN_UP_TOLERANCE, given_up
from btsmc.state import Reference, State, Vec4

# the controllers' nominal model as one flat row (`model_row`), the layout the laws read:
# f1..f9 and b1, b2, b3 of Eq. 13-14, gravity [m/s^2], mass [kg] (btsmc/dynamics.py)
F1, F2, F3, F4, F5, F6, F7, F8, F9, B1, B2, B3, GRAVITY, MASS = range(14)
MODEL_COLS = 14

__all__ = ["GIVEN_UP_TOLERANCE", "Controller", "given_up", "input_gains", "model_row"]


def model_row(m: ModelCoefficients) -> tuple[float, ...]:
    """The nominal model `m` as a row in the F1 .. MASS layout (MODEL_COLS floats)."""
    return (
        m.f1,
        m.f2,
        m.f3,
        m.f4,
        m.f5,
        m.f6,
        m.f7,
        m.f8,
        m.f9,
        m.b1,
        m.b2,
        m.b3,
        m.gravity,
        m.mass,
    )


def input_gains(model: Sequence[float], phi: float, theta: float) -> Vec4:
    """g_i of Eq. 14 for the model row `model` at roll phi, pitch theta [rad], in CHANNELS
    order: b1, b2, b3 and cos(phi)cos(theta)/m, the last clamped to >= 0.1/m (the g_z
    singularity, docs/btsmc.md#input-gains)."""
    cz = math.cos(phi) * math.cos(theta)
    return (model[B1], model[B2], model[B3], max(cz, 0.1) / model[MASS])


class Controller(ABC):
    """Base of the PID, SMC and BTSMC controllers.

    Args:
        params: validated parameters (the class's `Params`).
        model: the nominal Eq. 13 coefficients for the yaw convention in `params`.
        control_period_s: the time between calls [s], for integrators and adaptation laws.
    """

    name: ClassVar[str]
    Params: ClassVar[type[ControllerParams]]

    def __init__(
        self, params: ControllerParams, model: ModelCoefficients, control_period_s: float
    ) -> None:
        self.params = params
        self.model = model
        self.dt = control_period_s
        self.model_row = model_row(model)
        """the nominal model as a row in the F1 .. MASS layout (the laws' argument)"""
        self.diagnostic_names: tuple[str, ...] = self._diagnostic_names()
        self.diagnostics: list[float] = [0.0] * len(self.diagnostic_names)

    def _diagnostic_names(self) -> tuple[str, ...]:
        """Names of the diagnostics, e.g. 'phi.surface'; none by default."""
        return ()

    @abstractmethod
    def reset(self) -> None:
        """Clear every internal state (integrators, weights, gains) to its initial value."""

    @abstractmethod
    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        """The command (u1, u2, u3, u4) at time t [s]."""

    def realised(self, u: Vec4) -> None:
        """The (u1..u4) the rotors realised for the last command, told only when the mixer gave
        something up (anti-windup): an integrating state stops winding in a direction the
        rotors cannot follow. Called after `__call__` of the same control step; the default
        does nothing (a controller without integrating states)."""
        return None

    def input_gains(self, state: State) -> Vec4:
        """g_i of Eq. 14 at this state, in CHANNELS order: b1, b2, b3 and cos(phi)cos(theta)/m,
        the last clamped to >= 0.1/m (the g_z singularity, docs/btsmc.md#input-gains)."""

        return input_gains(self.model_row, state.phi, state.theta)
