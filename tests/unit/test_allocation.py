"""Allocation under rotor limits (btsmc/mixer.py, docs/allocation.md): exact when unsaturated,
roll and pitch kept first when saturated, never outside [0, w_max^2]."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btsmc.mixer import Mixer

finite = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(u1=st.floats(0.0, 43.0), u2=finite, u3=finite, u4=finite)
def test_every_rotor_stays_within_its_limits(vehicle, u1, u2, u3, u4):
    hi = vehicle.omega_max_rad_s**2
    for allocation in ("priority", "clip"):
        out = Mixer(vehicle, allocation=allocation)((u1, u2, u3, u4))
        assert all(0.0 <= w <= hi for w in out.omega_sq)
        assert all(math.isfinite(x) for x in out.given_up)


@settings(max_examples=300, deadline=None)
@given(
    u1=st.floats(5.0, 38.0),
    u2=st.floats(-2.0, 2.0),
    u3=st.floats(-2.0, 2.0),
    u4=st.floats(-0.5, 0.5),
)
def test_a_command_within_the_limits_maps_exactly_as_eq_11(vehicle, u1, u2, u3, u4):
    u = (u1, u2, u3, u4)
    exact = Mixer(vehicle, limits=False)(u)
    for allocation in ("priority", "clip"):
        out = Mixer(vehicle, allocation=allocation)(u)
        assert out.omega_sq == exact.omega_sq  # bit for bit
        assert out.given_up == (0.0,) * 4 and not out.any_saturated


@settings(max_examples=300, deadline=None)
@given(
    u1=st.sampled_from([-200.0, -5.0, 0.0, 60.0, 200.0]),
    r=st.floats(-0.95, 0.95),
    p=st.floats(-0.95, 0.95),
    u4=st.floats(-300.0, 300.0),
)
def test_saturated_commands_keep_roll_and_pitch(vehicle, u1, r, p, u4):
    """Any roll/pitch within what one pair of rotors can make (|u2|, |u3| <= K_P w_max^2) is
    realised exactly, whatever the collective and yaw ask; yaw and collective give way."""
    full = vehicle.thrust_coeff * vehicle.omega_max_rad_s**2
    u = (u1, r * full, p * full, u4)
    out = Mixer(vehicle)(u)
    assert out.realised_u[1] == pytest.approx(u[1], abs=1e-9 * full)
    assert out.realised_u[2] == pytest.approx(u[2], abs=1e-9 * full)
    assert out.given_up[1] == 0.0 and out.given_up[2] == 0.0
    for i in (0, 3):  # the rest is what was given up, requested minus realised
        assert out.given_up[i] == pytest.approx(u[i] - out.realised_u[i], abs=1e-6)


def test_yaw_goes_before_the_collective(vehicle):
    """Far past the maximum thrust the collective gives way and a small yaw is still made;
    clipping each rotor on its own loses that yaw."""
    u = (200.0, 0.0, 0.0, 0.5)
    assert Mixer(vehicle)(u).realised_u[3] == pytest.approx(0.5, rel=1e-9)
    assert Mixer(vehicle, allocation="clip")(u).realised_u[3] == 0.0


def test_an_unknown_allocation_is_refused(vehicle):
    with pytest.raises(ValueError, match="allocation"):
        Mixer(vehicle, allocation="best")  # type: ignore[arg-type]
