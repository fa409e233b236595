"""Both plants against the paper's model: hover, pure axis commands, and small-motion agreement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from btsmc.mixer import Mixer
from btsmc.plants import InitialState, plant_from_model
from btsmc.state import NO_DISTURBANCE, Disturbance
from btsmc.variants import make_variant
from btsmc.vehicle import DEFAULT_MODEL, load_vehicle, motor_lag_factor

PLANTS = ("mujoco", "analytic")


def _plant(name: str, dt: float, ideal: bool = False, motor_time_constant_s: float = 0.0):
    """The plant at hover. The rotors' lag is off by default (motor_time_constant_s = 0): these
    tests hold the plants to Eq. 12, whose rotors act at once; the lag has its own tests."""
    model = make_variant(DEFAULT_MODEL, {"motor_time_constant_s": motor_time_constant_s}).model
    actuation = "ideal" if ideal else "rotors"
    plant = plant_from_model(name, DEFAULT_MODEL, dt, actuation, model=model)
    w = plant.vehicle.hover_speed_rad_s
    plant.reset(InitialState(), (w, w, w, w))
    return plant


@pytest.mark.parametrize("name", PLANTS)
def test_hover_holds_for_one_second(name):
    """w_i = sqrt(m g / (4 K_P)) holds the vehicle within 1e-6 m for 1 s."""
    plant = _plant(name, 1e-4)
    w2 = plant.vehicle.hover_speed_rad_s**2
    worst = 0.0
    for _ in range(10_000):
        s = plant.step((w2, w2, w2, w2), NO_DISTURBANCE)
        worst = max(worst, abs(s.z), abs(s.position[0]), abs(s.position[1]))
    assert s.t == pytest.approx(1.0)
    assert worst < 1e-6
    assert max(abs(s.phi), abs(s.theta), abs(s.psi)) < 1e-9


# (channel index in the state, the u that commands it, the axis inertia index)
AXES = {"phi": (0, 1, 0), "theta": (1, 2, 1), "psi": (2, 3, 2)}


@pytest.mark.parametrize("name", PLANTS)
@pytest.mark.parametrize("axis", list(AXES))
def test_pure_axis_command_gives_eq12_acceleration(name, axis):
    """From hover at rest, a pure roll, pitch or yaw command: phi'' = d u2 / J_x,
    theta'' = d u3 / J_y, psi'' = u4 / J_z (Eq. 12, all other terms zero at rest).

    Tolerance: 1e-6 relative for roll and pitch. For yaw, MuJoCo adds the reaction torque of the
    rotors' spin-up (J_r w', the spin servos changing w_i): 4 kv dw / u4 ~ 0.4 % at the first
    step, absent from Eq. 12, so 1 % there (docs/analytic-vs-mujoco.md).
    """
    dt = 1e-5
    plant = _plant(name, dt)
    v = plant.vehicle
    mixer = Mixer(v)
    _, ui, ji = AXES[axis]
    u = [v.mass_kg * v.gravity_m_s2, 0.0, 0.0, 0.0]
    u[ui] = 0.05 if ui < 3 else 0.01
    out = mixer(tuple(u))
    assert not out.any_saturated
    s = plant.step(out.omega_sq, NO_DISTURBANCE)
    rates = (s.phi_rate, s.theta_rate, s.psi_rate)
    measured = rates[AXES[axis][0]] / dt
    torque = v.arm_length_m * u[ui] if ui < 3 else u[ui]
    expected = torque / v.inertia_kgm2[ji]
    rel = 1e-2 if (axis == "psi" and name == "mujoco") else 1e-6
    assert measured == pytest.approx(expected, rel=rel)
    # the other axes barely move: MuJoCo's rotor spin-up couples a little yaw into a roll step
    others = [r for k, r in enumerate(rates) if k != AXES[axis][0]]
    assert max(abs(r) for r in others) < 1e-3 * abs(rates[AXES[axis][0]])


@pytest.mark.parametrize("name", PLANTS)
def test_disturbance_is_the_same_physical_push(name):
    """A body torque of 0.1055 N m about x is phi'' = 0.1055 / J_x = 5 rad/s^2 on both plants
    (docs/btsmc.md#section-4-experiments); a 2.8 N z force is z'' = 2 m/s^2."""
    dt = 1e-5
    plant = _plant(name, dt)
    w2 = plant.vehicle.hover_speed_rad_s**2
    s = plant.step((w2,) * 4, Disturbance((0.1055, 0.0, 0.0), 2.8))
    assert s.phi_rate / dt == pytest.approx(0.1055 / 0.0211, rel=1e-5)
    assert s.z_rate / dt == pytest.approx(2.8 / 1.4, rel=1e-4)


def small_motion_sequence(vehicle, dt: float, duration: float):
    """A rotor-speed sequence that moves all three angles by less than 0.05 rad over `duration`:
    phi = 0.02 (1 - cos 2 pi t), theta = 0.015 (1 - cos 3 t), psi = 0.02 (1 - cos 2 t) open loop."""
    mixer = Mixer(vehicle)
    jx, jy, jz = vehicle.inertia_kgm2
    d = vehicle.arm_length_m
    mg = vehicle.mass_kg * vehicle.gravity_m_s2
    for n in range(round(duration / dt)):
        t = n * dt
        u2 = jx * 0.02 * (2 * math.pi) ** 2 * math.cos(2 * math.pi * t) / d
        u3 = jy * 0.015 * 9.0 * math.cos(3.0 * t) / d
        u4 = jz * 0.02 * 4.0 * math.cos(2.0 * t)
        out = mixer((mg, u2, u3, u4))
        assert not out.any_saturated
        yield out.omega_sq


# Plant agreement: tolerance 2e-3 rad on each angle and 1e-3 m on z, over 2 s with |angles| <
# 0.05 rad and the same rotor-speed sequence. The largest term that separates the plants there
# is Eq. 12's use of Euler rates as body rates (Eq. 3 dropped): MuJoCo's phi' = p + (q sin phi +
# r cos phi) tan theta differs from p by about r theta = 0.08 rad/s x 0.03 rad = 2.4e-3 rad/s at
# the peaks, which over the 2 s oscillation integrates to ~1e-3 rad (measured: 1.1e-3 rad on phi,
# 8e-4 on theta and psi, 5e-5 m on z). The friction form (K_fa ~5e-4 times rate^2: ~1e-6 rad),
# the gyroscopic sign (J_r Xi-bar q: ~1e-7 rad) and the rotors' spin-up reaction in yaw (0.4 %
# of the yaw torque) are smaller. docs/analytic-vs-mujoco.md measures each one.
AGREEMENT_TOL_RAD = 2e-3
AGREEMENT_TOL_M = 1e-3


def test_plants_agree_for_small_motions():
    dt = 1e-4
    plants = [_plant(n, dt) for n in PLANTS]
    v = plants[0].vehicle
    worst = np.zeros(4)
    peak = 0.0
    for w2 in small_motion_sequence(v, dt, 2.0):
        a, b = (p.step(w2, NO_DISTURBANCE) for p in plants)
        diff = np.abs(np.subtract((a.phi, a.theta, a.psi, a.z), (b.phi, b.theta, b.psi, b.z)))
        worst = np.maximum(worst, diff)
        peak = max(peak, abs(a.phi), abs(a.theta), abs(a.psi))
    print(f"max |difference| phi, theta, psi [rad], z [m]: {worst}; peak angle {peak:.4f} rad")
    assert 0.02 < peak < 0.05  # the sequence really moves the vehicle, and only a little
    assert worst[:3].max() < AGREEMENT_TOL_RAD
    assert worst[3] < AGREEMENT_TOL_M


@pytest.mark.parametrize("name", PLANTS)
def test_rotor_lag_is_first_order_and_the_same_on_both_plants(name):
    """Under `rotors` actuation a step in the w^2 command reaches 1 - exp(-t / tau_m) of its
    size (the exact discrete lag), on both plants alike; `ideal` acts at once."""
    tau = load_vehicle().motor_time_constant_s
    assert tau > 0.0  # the bundled vehicle has a lag (models/quadrotor.xml)
    dt = 1e-4
    plant = _plant(name, dt, motor_time_constant_s=tau)
    w2 = plant.vehicle.hover_speed_rad_s**2
    target = 1.2 * w2
    n = round(tau / dt)
    s = plant.state
    for _ in range(n):
        before, s = s, plant.step((target,) * 4, NO_DISTURBANCE)
    # the thrust acting in step n, from the vertical acceleration: m z'' = 4 K_P w^2 - m g
    share = (s.z_rate - before.z_rate) / dt / (0.2 * 9.81)
    k = motor_lag_factor(tau, dt)
    assert share == pytest.approx(1.0 - (1.0 - k) ** n, rel=1e-3)
    assert share == pytest.approx(1.0 - math.exp(-1.0), rel=1e-2)
    ideal = _plant(name, dt, ideal=True, motor_time_constant_s=tau)
    s = ideal.step((target,) * 4, NO_DISTURBANCE)
    assert s.z_rate / dt == pytest.approx(0.2 * 9.81, rel=1e-3)  # 20 % more thrust at once
