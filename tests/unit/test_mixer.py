"""Eq. 10 and Eq. 11: round trip, rank, limits and the saturation report."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btsmc.dynamics import YawConvention
from btsmc.mixer import Mixer


@pytest.mark.parametrize("yaw", list(YawConvention))
def test_mixer_is_full_rank_and_closed_form_equals_inverse(vehicle, yaw):
    mixer = Mixer(vehicle, yaw)
    assert np.linalg.matrix_rank(mixer.matrix) == 4
    rng = np.random.default_rng(1)
    for _ in range(20):
        u = tuple(rng.normal(size=4) * (10, 1, 1, 0.1))
        assert np.allclose(mixer.to_omega_sq(u), mixer.inverse @ np.array(u), rtol=1e-12, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(
    u1=st.floats(0.0, 40.0),
    u2=st.floats(-1.0, 1.0),
    u3=st.floats(-1.0, 1.0),
    u4=st.floats(-0.05, 0.05),
)
def test_unlimited_mixer_round_trips(vehicle, u1, u2, u3, u4):
    mixer = Mixer(vehicle, limits=False)
    out = mixer((u1, u2, u3, u4))
    assert np.allclose(out.realised_u, (u1, u2, u3, u4), rtol=1e-9, atol=1e-9)
    assert not out.any_saturated


def test_hover_needs_the_table_1_rotor_speed(vehicle):
    mixer = Mixer(vehicle)
    out = mixer((vehicle.mass_kg * vehicle.gravity_m_s2, 0.0, 0.0, 0.0))
    assert out.rotor_speeds == pytest.approx((vehicle.hover_speed_rad_s,) * 4, rel=1e-12)
    assert vehicle.hover_speed_rad_s == pytest.approx(33.98, abs=0.01)


def test_limits_clamp_and_report(vehicle):
    mixer = Mixer(vehicle)
    wmax2 = vehicle.omega_max_rad_s**2
    out = mixer((200.0, 0.0, 0.0, 0.0))  # far past the maximum thrust
    assert out.omega_sq == (wmax2,) * 4
    assert out.saturated == (True,) * 4
    requested = 200.0 / (4 * vehicle.thrust_coeff)
    assert out.saturation[0] == pytest.approx(requested - wmax2)
    assert out.realised_u[0] == pytest.approx(4 * vehicle.thrust_coeff * wmax2)
    low = mixer((-5.0, 0.0, 0.0, 0.0))  # negative thrust cannot be made
    assert low.omega_sq == (0.0,) * 4 and low.rotor_speeds == (0.0,) * 4
    assert low.realised_u[0] == 0.0 and low.any_saturated


def test_ideal_mixer_passes_negative_thrust(vehicle):
    out = Mixer(vehicle, limits=False)((-5.0, 0.1, 0.0, 0.0))
    assert out.realised_u[0] == pytest.approx(-5.0)
    assert min(out.omega_sq) < 0.0
