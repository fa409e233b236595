"""The `references.position` block (docs/scenarios.md#position, docs/trajectories.md): which
path, where, how large, how fast; each kind builds its `Path`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, Field, model_validator

from btsmc.errors import STRICT
from btsmc.trajectories.paths import MAX_SEGMENTS, NO_COEFFS, path_at, path_row

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Point = Annotated[list[float], Field(min_length=3, max_length=3)]


@dataclass(frozen=True)
class Path:
    """A position path ready to evaluate: its PATH_COLS row and its polynomial coefficients
    (btsmc/trajectories/paths.py)."""

    row: np.ndarray
    coeffs: np.ndarray

    def at(self, t: float) -> tuple[float, ...]:
        """Position [m], velocity, acceleration, jerk, snap (x, y, z each) at t [s]."""
        return path_at(self.row, self.coeffs, t)

    def position(self, t: float) -> tuple[float, float, float]:
        """The reference point [m] at t [s]."""
        p = self.at(t)
        return (float(p[0]), float(p[1]), float(p[2]))


class HoverPath(BaseModel):
    """Hold the point `center` [m]."""

    model_config = STRICT
    type: Literal["hover"]
    center: Point
    """the point held [m]"""

    def path(self) -> Path:
        return Path(path_row("hover", self.center), NO_COEFFS)


class _Loop(BaseModel):
    model_config = STRICT
    center: Point
    """the centre of the path [m]"""
    period: Positive
    """one loop [s]"""
    start: NonNegative = 0.0
    """hover at the start point until then [s]"""
    ramp: NonNegative | None = None
    """the time the phase rate takes to rise from 0 to 2 pi / period [s]; default one period;
    0: at once (the derivatives jump at `start`)"""

    def _row(self, kind: str, size: list[float]) -> Path:
        ramp = self.period if self.ramp is None else self.ramp
        row = path_row(kind, self.center, size, self.period, self.start, ramp)
        return Path(row, NO_COEFFS)


class CirclePath(_Loop):
    """centre + R (cos th, sin th, 0), R = size[0] [m]; starts at centre + (R, 0, 0)."""

    type: Literal["circle"]
    size: Annotated[list[Positive], Field(min_length=1, max_length=2)]
    """[R] (or [R, R]): the radius [m]"""

    def path(self) -> Path:
        return self._row("circle", [self.size[0], self.size[0]])


class Figure8Path(_Loop):
    """centre + (A sin th, B sin 2 th, 0), [A, B] = size [m]; starts at the centre."""

    type: Literal["figure8"]
    size: Annotated[list[Positive], Field(min_length=2, max_length=2)]
    """[A, B]: the half-extents along x and y [m]"""

    def path(self) -> Path:
        return self._row("figure8", list(self.size))


class WaypointsPath(BaseModel):
    """A minimum-snap path through `points` [m] at `times` [s] (btsmc/trajectories/minsnap.py)."""

    model_config = STRICT
    type: Literal["waypoints"]
    points: Annotated[list[Point], Field(min_length=2, max_length=MAX_SEGMENTS + 1)]
    """the waypoints [m], [x, y, z] each (2 to 33)"""
    times: Annotated[list[NonNegative], Field(min_length=2, max_length=MAX_SEGMENTS + 1)]
    """the time of each waypoint [s], increasing"""

    @model_validator(mode="after")
    def _times_match(self) -> WaypointsPath:
        if len(self.times) != len(self.points):
            raise ValueError(
                f"times has {len(self.times)} entries and points {len(self.points)}: one time "
                "per point"
            )
        for a, b in zip(self.times, self.times[1:], strict=False):
            if b <= a:
                raise ValueError(f"times must increase: {b} s comes after {a} s")
        return self

    def path(self) -> Path:
        from btsmc.trajectories.minsnap import waypoint_coefficients

        row = path_row("waypoints", self.points[0], times=self.times)
        return Path(row, waypoint_coefficients(self.points, self.times))


PositionSpec = Annotated[
    HoverPath | CirclePath | Figure8Path | WaypointsPath, Field(discriminator="type")
]
PATH_TYPES = ("circle", "figure8", "hover", "waypoints")
