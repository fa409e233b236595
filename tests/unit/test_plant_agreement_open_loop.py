"""Open-loop agreement of the two plants: the same recorded command sequence, replayed.

The closed-loop run on one plant records the w_i^2 it applied; the other plant replays exactly
that sequence open loop. For small motions the plants must agree within the tolerances below; at
1 rad they do not, and the comparison must say so with numbers rather than fail or hide it.

Tolerances (2 s at 1e-3 s, PID, the paper's sine references scaled to A = 0.05 rad):
  angles: 5e-3 rad. The largest term separating the plants at small angles is Eq. 12's use of
    Euler rates as body rates (Eq. 3 dropped): phi' - p = tan(theta)(q sin(phi) + r cos(phi)),
    of order A * (A omega_psi) = 0.05 * 0.05 rad/s, which integrated over T = 2 s bounds the
    angle difference by A^2 omega T = 5e-3 rad (measured: 2.4e-3 rad on phi, 7e-4 on theta and
    psi). The gyroscopic sign (J_r Xi-bar ~ 1e-7 of the torques), the friction form (K_fa/J ~
    0.025 times rate^2 ~ 6e-5 rad/s^2) and the rotors' spin-up reaction are smaller.
  z: 1e-3 m. z sees the attitude only through cos(phi)cos(theta) u1, a second-order term; the
    measured difference is 3.4e-4 m.
  x, y: g * 5e-3 rad * T^2 / 2 = 0.098 m: the horizontal position integrates the attitude
    difference twice through the thrust direction (the coupling through x-y motion; measured
    2.5e-2 m on y).
  "floor": the rigid-body variant of the analytic plant (Eq. 3 kept, physical friction, no
    gyroscopic term) against MuJoCo with its rotors held at rest, i.e. every listed difference
    removed: 5e-4 rad / 5e-3 m at 1 rad over 2 s. What remains is MuJoCo applying the drag from
    the previous step's velocity (held over the step) against RK4 evaluating it in every stage,
    and the rotors' brake servos (measured 7e-5 rad, 1.6e-3 m at 1e-3 s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from btsmc.compare import compare, measure_effects, replay, with_attitude_amplitude
from btsmc.plants import make_plant
from btsmc.scenario import load_scenario

TOL_ANGLE_RAD = 5e-3
TOL_Z_M = 1e-3
TOL_XY_M = 9.81 * TOL_ANGLE_RAD * 2.0**2 / 2.0
TOL_FLOOR_RAD = 5e-4
TOL_FLOOR_M = 5e-3


@pytest.fixture(scope="module")
def small(agreement_sine_file):
    return compare(with_attitude_amplitude(load_scenario(agreement_sine_file), 0.05))


@pytest.fixture(scope="module")
def large(agreement_sine_file):
    return compare(with_attitude_amplitude(load_scenario(agreement_sine_file), 1.0))


@pytest.mark.parametrize("target", ["analytic", "mujoco"])
def test_small_motions_agree_open_loop(small, target):
    o = small.open_loop[target]
    assert o.status == "ok" and len(o.t) == 2000
    div = o.divergence()
    print({c: f"{d['max_abs']:.2e}" for c, d in div.items()})
    peak = np.abs(o.source_outputs[:, :3]).max()
    assert 0.04 < peak < 0.1  # the vehicle really moves, and only a little
    for c in ("phi", "theta", "psi"):
        assert div[c]["max_abs"] < TOL_ANGLE_RAD, c
    assert div["z"]["max_abs"] < TOL_Z_M
    assert div["x"]["max_abs"] < TOL_XY_M and div["y"]["max_abs"] < TOL_XY_M
    # ... and yet the plants are not the same model: the difference is measurable
    assert max(div[c]["max_abs"] for c in ("phi", "theta", "psi")) > 1e-5


def test_at_one_radian_the_difference_is_reported(large):
    for target, o in large.open_loop.items():
        div = o.divergence()
        worst = max(div[c]["max_abs"] for c in ("phi", "theta", "psi"))
        assert math.isfinite(worst) and worst > 0.1, target  # far past the small-motion tolerance
        first = min(div[c]["t_exceed"] for c in ("phi", "theta", "psi") if div[c]["t_exceed"])
        assert 0.0 < first < 1.0
        js = o.as_json()
        assert js["divergence"]["phi"]["max_abs"] == div["phi"]["max_abs"]
        assert js["status"] == o.status


def test_replaying_a_run_on_its_own_plant_reproduces_it_exactly(large):
    s = large.scenario
    for name in ("analytic", "mujoco"):
        rec = large.recordings[name]
        r = replay(s, make_plant(s, name=name), rec.omega_sq)
        assert r.status == "ok"
        np.testing.assert_array_equal(r.outputs, rec.outputs())


def test_removing_every_listed_difference_leaves_only_the_integration_floor(large):
    omega_sq = large.recordings["mujoco"].omega_sq
    results = {r.effect.key: r for r in measure_effects(large.scenario, omega_sq)}
    floor = results["floor"].as_json()["divergence"]
    euler = results["euler-rates"].as_json()["divergence"]
    print({c: f"{d['max_abs']:.2e}" for c, d in floor.items()})
    for c in ("phi", "theta", "psi"):
        assert floor[c]["max_abs"] < TOL_FLOOR_RAD, c
    for c in ("z", "x", "y"):
        assert floor[c]["max_abs"] < TOL_FLOOR_M, c
    # at 1 rad, Eq. 3 is the difference that matters, by orders of magnitude
    assert euler["phi"]["max_abs"] > 100 * floor["phi"]["max_abs"]
    for key in ("gyro-sign", "gyroscopic", "friction", "rotor-spin"):
        d = results[key].as_json()["divergence"]
        assert 0.0 < max(d[c]["max_abs"] for c in ("phi", "theta", "psi")) < euler["phi"]["max_abs"]
