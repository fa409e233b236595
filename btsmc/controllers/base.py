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
from typing import ClassVar

from btsmc.controllers.params import ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.state import Reference, State, Vec4

GIVEN_UP_TOLERANCE = 1e-9
"""a difference between requested and realised u_i below this, relative to max(1, |u_i|), is
the mixer's rounding: the channel got what it asked"""


def given_up(requested: float, realised: float) -> float:
    """requested - realised, or 0.0 when that is rounding (GIVEN_UP_TOLERANCE)."""
    d = requested - realised
    return d if abs(d) > GIVEN_UP_TOLERANCE * max(1.0, abs(requested)) else 0.0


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

        m = self.model
        cz = math.cos(state.phi) * math.cos(state.theta)
        return (m.b1, m.b2, m.b3, max(cz, 0.1) / m.mass)
