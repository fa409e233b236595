"""Outside controllers for tests/integration/test_outside_controller_cli.py: a PD law whose
only state is set in `reset()` (none in `__init__`), and two that raise mid-run.

`ResetOnlyPD` keeps its last error in `_last` (for nothing but to need it set); `RaisesInCall`
raises from t = 0.05 s on; `RaisesInReset` raises on every reset after its first (the load's
probe resets it once; the run's own reset is the second).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from btsmc import Channels, Controller, ControllerParams, Reference, State

NonNegative = Annotated[float, Field(ge=0.0)]


class PDParams(ControllerParams):
    kp: Channels[NonNegative] = Channels.all(64.0)
    """proportional gain K_p [1/s^2]"""
    kd: Channels[NonNegative] = Channels.all(16.0)
    """derivative gain K_d [1/s]"""


class ResetOnlyPD(Controller):
    """u = (x_d'' - K_p e - K_d e' [+ g on z]) / g_i per channel; state set only in reset()."""

    name = "reset-only-pd"
    Params = PDParams

    def reset(self) -> None:
        self._kp = self.params.kp.as_tuple()  # type: ignore[attr-defined]
        self._kd = self.params.kd.as_tuple()  # type: ignore[attr-defined]
        self._last = [0.0, 0.0, 0.0, 0.0]

    def __call__(self, t: float, state: State, ref: Reference) -> tuple[float, float, float, float]:
        gains = self.input_gains(state)
        x = (state.phi, state.theta, state.psi, state.z)
        dx = (state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate)
        value, rate, accel = ref
        u = [0.0, 0.0, 0.0, 0.0]
        for i in range(4):
            e, de = x[i] - value[i], dx[i] - rate[i]
            self._last[i] = e
            u[i] = (accel[i] - self._kp[i] * e - self._kd[i] * de) / gains[i]
        u[3] += self.model.gravity / gains[3]
        return (u[3], u[0], u[1], u[2])


class RaisesInCall(ResetOnlyPD):
    def __call__(self, t: float, state: State, ref: Reference) -> tuple[float, float, float, float]:
        if t >= 0.05:
            raise RuntimeError("boom at 50 ms")
        return super().__call__(t, state, ref)


class RaisesInReset(ResetOnlyPD):
    resets = 0

    def reset(self) -> None:
        type(self).resets += 1
        if type(self).resets > 1:
            raise ValueError("cannot reset twice")
        super().reset()
