"""The position paths (btsmc/trajectories): the minimum-snap reference against the package's own
evaluation, the closed forms' derivatives against finite differences, the smooth start, and the
position law's attitude against the thrust direction it stands for."""

from __future__ import annotations

import math

import minsnap_trajectories as ms
import numpy as np
import pytest

from btsmc.position.law import attitude_of_thrust
from btsmc.trajectories.minsnap import plan
from btsmc.trajectories.paths import path_at
from btsmc.trajectories.spec import CirclePath, Figure8Path, WaypointsPath

POINTS = [[0, 0, 1], [1, 0, 1.5], [1, 1, 1], [0, 1, 0.5], [0, 0, 1]]
TIMES = [0.0, 2.0, 4.0, 6.0, 8.0]


def _waypoints():  # type: ignore[no-untyped-def]
    return WaypointsPath(type="waypoints", points=POINTS, times=TIMES).path()


def test_minimum_snap_matches_the_package_and_passes_the_points() -> None:
    path = _waypoints()
    ts = np.linspace(0.0, 8.0, 81)[:-1]  # from t = 8 s on the path holds the last point
    theirs = ms.compute_trajectory_derivatives(plan(POINTS, TIMES), ts, 5)  # (order, t, axis)
    for k, t in enumerate(ts):
        ours = path_at(path.row, path.coeffs, float(t))
        for order in range(5):
            np.testing.assert_allclose(
                ours[3 * order : 3 * order + 3], theirs[order, k], rtol=1e-9, atol=1e-9
            )
    for p, t in zip(POINTS, TIMES, strict=True):  # position exact at every waypoint
        np.testing.assert_allclose(path.position(t), p, atol=1e-9)


@pytest.mark.parametrize("t_inner", TIMES[1:-1])
def test_minimum_snap_velocity_and_acceleration_are_continuous(t_inner: float) -> None:
    path = _waypoints()
    before = path_at(path.row, path.coeffs, t_inner - 1e-9)
    after = path_at(path.row, path.coeffs, t_inner)
    np.testing.assert_allclose(before[3:9], after[3:9], atol=1e-6)  # velocity, acceleration
    assert max(abs(v) for v in after[3:6]) > 0.05  # it does move through the inner points


def test_minimum_snap_holds_the_ends() -> None:
    path = _waypoints()
    for t, p in ((-1.0, POINTS[0]), (9.0, POINTS[-1])):
        sample = path_at(path.row, path.coeffs, t)
        np.testing.assert_allclose(sample[:3], p, atol=1e-9)
        assert sample[3:] == (0.0,) * 12


@pytest.mark.parametrize(
    "spec",
    [
        Figure8Path(type="figure8", center=[0, 0, 1], size=[1.0, 0.5], period=8.0, start=1.0),
        CirclePath(type="circle", center=[0.5, 0, 2], size=[0.7], period=5.0, ramp=2.0),
    ],
)
def test_closed_forms_derivatives_agree_with_finite_differences(spec) -> None:  # type: ignore[no-untyped-def]
    path = spec.path()
    h = 1e-5
    for t in (0.3, 1.5, 4.2, 8.9, 11.0, 15.5):
        s0, sp, sm = path.at(t), path.at(t + h), path.at(t - h)
        for order in range(4):
            fd = [(sp[3 * order + i] - sm[3 * order + i]) / (2 * h) for i in range(3)]
            np.testing.assert_allclose(s0[3 * order + 3 : 3 * order + 6], fd, rtol=1e-5, atol=1e-5)


def test_the_phase_ramp_starts_from_hover_without_a_jump() -> None:
    path = Figure8Path(type="figure8", center=[0, 0, 1], size=[1.0, 0.5], period=8.0, start=1.0)
    at = path.path().at
    assert at(0.5) == (0.0, 0.0, 1.0) + (0.0,) * 12
    start, ramp_end = at(1.0 + 1e-7), at(9.0 - 1e-7)
    assert max(abs(v) for v in start[3:]) < 1e-6  # every derivative starts from 0
    after = at(9.0 + 1e-7)
    np.testing.assert_allclose(ramp_end[3:], after[3:], atol=1e-4)  # and joins the loop smoothly
    for t in (9.5, 11.0, 14.2):  # then the loop at its full rate: one period apart, the same
        np.testing.assert_allclose(at(t), at(t + 8.0), atol=1e-9)


@pytest.mark.parametrize("psi", [0.0, 0.4, -1.2])
def test_the_attitude_points_the_thrust_along_the_force(psi: float) -> None:
    f = (1.3, -0.7, 9.0)
    phi, theta, *_ = attitude_of_thrust(f, (0.0,) * 3, (0.0,) * 3, psi, 0.0, 0.0)
    # the body z axis of ZYX Euler angles (Eq. 12's thrust direction)
    cphi, sphi, cth, sth = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    axis = (cphi * sth * cpsi + sphi * spsi, cphi * sth * spsi - sphi * cpsi, cphi * cth)
    np.testing.assert_allclose(axis, np.array(f) / np.linalg.norm(f), atol=1e-12)


def test_the_attitude_rates_are_the_derivatives_of_the_attitude() -> None:
    def force(t: float) -> tuple[tuple[float, ...], ...]:
        return (
            (math.sin(t), 0.5 * math.cos(2 * t), 9.8 + 0.3 * t * t),
            (math.cos(t), -math.sin(2 * t), 0.6 * t),
            (-math.sin(t), -2 * math.cos(2 * t), 0.6),
        )

    def yaw(t: float) -> tuple[float, float, float]:
        return (0.3 * math.sin(t), 0.3 * math.cos(t), -0.3 * math.sin(t))

    h, t = 1e-5, 0.7
    now = attitude_of_thrust(*force(t), *yaw(t))
    up, down = (
        attitude_of_thrust(*force(t + h), *yaw(t + h)),
        attitude_of_thrust(*force(t - h), *yaw(t - h)),
    )
    for i in range(2):  # phi, theta: the rate, then the acceleration
        assert now[2 + i] == pytest.approx((up[i] - down[i]) / (2 * h), rel=1e-6, abs=1e-8)
        assert now[4 + i] == pytest.approx((up[2 + i] - down[2 + i]) / (2 * h), rel=1e-5, abs=1e-7)
