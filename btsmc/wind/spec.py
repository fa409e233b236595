"""The scenario's `wind:` block (docs/scenarios.md#wind): its keys, types, ranges and units.

Checked like the rest of the file (btsmc/scenario/spec.py): strict, unknown keys are errors;
`check_wind` adds what needs the whole scenario (a gust that starts after the run ends).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from btsmc.errors import STRICT

NonNegative = Annotated[float, Field(ge=0.0)]
Positive = Annotated[float, Field(gt=0.0)]
Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
"""x, y, z in the world frame (z up) [m/s]"""
Sigmas = Annotated[list[NonNegative], Field(min_length=3, max_length=3)]
"""sigma_u, sigma_v, sigma_w [m/s]"""


class TurbulenceSpec(BaseModel):
    """Dryden turbulence (btsmc/wind/dryden.py): a named `intensity`, or the three `sigma`."""

    model_config = ConfigDict(
        **STRICT,
        json_schema_extra={"oneOf": [{"required": ["intensity"]}, {"required": ["sigma"]}]},
    )
    model: Literal["dryden"] = "dryden"
    """the turbulence model: `dryden` (MIL-F-8785C's Dryden spectra at low altitude)"""
    intensity: Literal["light", "moderate", "severe"] | None = None
    """MIL-F-8785C's low-altitude intensities (W20 = 15, 30, 45 kt)"""
    sigma: Sigmas | None = None
    """(sigma_u, sigma_v, sigma_w) [m/s], instead of an intensity"""

    @model_validator(mode="after")
    def _one_of(self) -> TurbulenceSpec:
        if (self.intensity is None) == (self.sigma is None):
            raise ValueError("give exactly one of 'intensity' (light, moderate, severe) or 'sigma'")
        return self


class GustSpec(BaseModel):
    """A 1-cos gust: amplitude (1 - cos(2 pi (t - start) / duration)) / 2 for
    start <= t < start + duration, its peak `amplitude` half way."""

    model_config = STRICT
    start: NonNegative
    """[s]"""
    duration: Positive
    """[s]"""
    amplitude: Vector3
    """the peak wind of the gust [m/s, world frame]"""


class WindSpec(BaseModel):
    """The wind the drag sees (docs/model.md#wind): mean + turbulence + gusts [m/s, world]."""

    model_config = STRICT
    mean: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    """the mean wind x, y, z [m/s, world frame, z up]"""
    turbulence: TurbulenceSpec | None = None
    """Dryden turbulence on top of the mean; none: no turbulence"""
    gusts: list[GustSpec] = Field(default_factory=list)
    """1-cos gusts on top of the mean and the turbulence, in any order, overlapping or not"""


def check_wind(
    wind: WindSpec | None, duration_s: float, fail: Callable[[tuple, str], None]
) -> None:
    """Call `fail(field path, message)` for a gust that starts at or after the run's end."""
    if wind is None:
        return
    for i, g in enumerate(wind.gusts):
        if g.start >= duration_s:
            fail(
                ("wind", "gusts", i, "start"),
                f"starts at {g.start} s, after the run ends ({duration_s} s)",
            )
