"""The waypoint path: a minimum-snap polynomial through the points, from `minsnap_trajectories`
(docs/trajectories.md#waypoints).

The package plans the path (Bry and Roy's closed-form minimum-snap solution, degree-7
polynomials, position, velocity, acceleration and jerk continuous at the inner waypoints; at the
first and the last waypoint velocity, acceleration and jerk 0, so that the path leaves and joins
a hover with only the snap jumping there). `waypoint_coefficients` converts its result once,
when the scenario is built, into the coefficient array `path_at` evaluates (segments x 3 axes x
POLY_COEFFS, lowest power first, in the time since the segment's start), so that evaluation is a
plain numeric function the batch compiles.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from btsmc.trajectories.paths import POLY_COEFFS

DEGREE = POLY_COEFFS - 1
"""the polynomials' degree (7: the lowest with four free derivatives at each end of a segment)"""
CONTINUOUS_ORDERS = 4
"""derivatives held continuous at the inner waypoints: position, velocity, acceleration, jerk"""


def plan(points: Sequence[Sequence[float]], times: Sequence[float]):  # type: ignore[no-untyped-def]
    """The package's PiecewisePolynomialTrajectory through `points` [m] at `times` [s]."""
    import minsnap_trajectories as ms

    last = len(points) - 1
    rest = np.zeros(3)
    waypoints = [  # at rest at both ends: velocity, acceleration and jerk 0
        ms.Waypoint(
            time=float(t),
            position=np.asarray(p, float),
            **({"velocity": rest, "acceleration": rest, "jerk": rest} if i in (0, last) else {}),
        )
        for i, (p, t) in enumerate(zip(points, times, strict=True))
    ]
    return ms.generate_trajectory(
        waypoints,
        degree=DEGREE,
        idx_minimized_orders=4,
        num_continuous_orders=CONTINUOUS_ORDERS,
        algorithm="closed-form",
    )


def waypoint_coefficients(points: Sequence[Sequence[float]], times: Sequence[float]) -> np.ndarray:
    """The minimum-snap path through `points` [m] at `times` [s] as the (segments, 3,
    POLY_COEFFS) array of `path_at`."""
    coefficients = np.asarray(plan(points, times).coefficients, dtype=float)  # (seg, coeff, axis)
    return np.ascontiguousarray(coefficients.transpose(0, 2, 1))
