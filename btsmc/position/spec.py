"""The `position_controller:` block of a scenario (docs/scenarios.md#position): the outer law,
its gains and its rate."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from btsmc.errors import STRICT
from btsmc.position.law import G_INTEGRAL, G_KD, G_KI, G_KP, G_TILT, GAIN_COLS

NonNegative = Annotated[float, Field(ge=0.0)]
Positive = Annotated[float, Field(gt=0.0)]


class PositionParams(BaseModel):
    """The PD/PID position loop's gains (btsmc/position/law.py), the same on x and y."""

    model_config = STRICT
    kp: NonNegative = 4.0
    """K_p [1/s^2]: with K_d, a double pole at -2 rad/s of the error's closed loop"""
    kd: NonNegative = 4.0
    """K_d [1/s]"""
    ki: NonNegative = 0.0
    """K_i [1/s^3]; 0: a PD loop"""
    max_tilt: Annotated[float, Field(gt=0.0, lt=1.5)] = 0.5
    """the largest phi_d, theta_d the loop asks for [rad]"""
    integral_limit: Positive = 2.0
    """the largest acceleration the integral may ask for [m/s^2]"""

    def row(self) -> tuple[float, ...]:
        """The gains as the row `position_law` reads (GAIN_COLS floats)."""
        row = [0.0] * GAIN_COLS
        row[G_KP], row[G_KI], row[G_KD] = self.kp, self.ki, self.kd
        row[G_TILT], row[G_INTEGRAL] = self.max_tilt, self.integral_limit
        return tuple(row)


class PositionControllerSpec(BaseModel):
    """The `position_controller:` block."""

    model_config = STRICT
    type: Literal["pid"] = "pid"
    """the outer law: `pid` (a PD/PID on the position error with feed-forward)"""
    params: PositionParams = Field(default_factory=PositionParams)
    rate: Positive | None = None
    """the position loop's rate [Hz], at most the control rate; null: every control step"""
