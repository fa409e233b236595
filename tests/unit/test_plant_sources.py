"""The plant pieces written once (btsmc/plants/eq12.py, rotors.py, mujoco_io.py and
btsmc/rotations.py): numba's compilation of each gives the interpreter's numbers bit for bit, the
plants run them, and the batch compiles its analytic kernel once for every kind of block."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from btsmc.plants import eq12, mujoco_io, rotors
from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState
from btsmc.rotations import euler_state, quat_from_euler
from btsmc.state import Disturbance
from btsmc.sweep import scenario_with
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT, load_model, vehicle_from_model

VEHICLE = vehicle_from_model(load_model(DEFAULT_MODEL), DEFAULT_MODEL)
BODY = eq12.body_constants(VEHICLE)
ROTOR = eq12.rotor_constants(VEHICLE)


@njit
def _compiled_step(x, h, acting, torque, force_z, wind, body, rotor, gyro, horizontal, scheme):  # type: ignore[no-untyped-def]
    return eq12.eq12_step(
        eq12.eq12_rates, x, h, acting, torque, force_z, wind, body, rotor, gyro, horizontal,
        scheme,
    )  # fmt: skip


def _states(n: int) -> list[tuple[float, ...]]:
    rng = np.random.default_rng(17)
    return [tuple(float(v) for v in rng.normal(0.0, 0.7, 12)) for _ in range(n)]


SCHEMES = (eq12.INTEGRATOR_RK4, eq12.INTEGRATOR_EULER, eq12.INTEGRATOR_SEMI_IMPLICIT_EULER)


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("horizontal", [True, False])
def test_compiled_eq12_step_is_the_interpreted_one_bit_for_bit(
    horizontal: bool, scheme: int
) -> None:
    hover = VEHICLE.hover_speed_rad_s**2
    for i, x in enumerate(_states(20)):
        acting = (hover * 1.1, hover * 0.9, hover * (1.0 + 0.01 * i), -1.0 if i % 5 == 0 else hover)
        wind = (0.0, 0.0, 0.0) if i % 2 else (3.0, -1.0, 0.5)
        args = (x, 1e-3, acting, (0.01, -0.02, 0.003), 0.4, wind, BODY, ROTOR, 1.0, horizontal)
        args = (*args, scheme)
        want = eq12.eq12_step(eq12.eq12_rates, *args)
        got = _compiled_step(*args)
        assert got[0] == want[0] and got[1] == want[1], i
        if not horizontal:  # x'' = y'' = 0: the positions move with their rates only
            assert got[0][3:5] == x[3:5]


def test_the_analytic_plant_steps_with_eq12_step() -> None:
    plant = AnalyticPlant(VEHICLE, 1e-3)
    w = VEHICLE.hover_speed_rad_s
    plant.reset(InitialState(phi=0.1, theta=-0.05, z=1.0, psi_rate=0.2), (w, w, w, w))
    x0 = plant._x
    dist = Disturbance((0.01, 0.0, -0.02), 0.5)
    cmd = (w * w * 1.05, w * w, w * w * 0.95, w * w)
    state = plant.step(cmd, dist)
    x1, speeds = eq12.eq12_step(
        eq12.eq12_rates, x0, 1e-3, cmd, dist.torque_body, dist.force_z, dist.wind, BODY, ROTOR,
        1.0, True, eq12.INTEGRATOR_RK4,
    )  # fmt: skip
    assert (state.phi, state.theta, state.psi, state.z) == (x1[6], x1[7], x1[8], x1[2])
    assert state.rotor_speeds == speeds


@njit
def _compiled_euler_state(x, y, z, w, p, q, r, psi):  # type: ignore[no-untyped-def]
    return euler_state(x, y, z, w, p, q, r, psi)


def test_compiled_euler_state_is_the_interpreted_one_and_unwraps() -> None:
    for phi, theta, psi in [(0.1, -0.2, 3.1), (-1.2, 0.7, -3.0), (0.0, 1.2, 0.5)]:
        q = quat_from_euler(phi, theta, psi)
        args = (*q, 0.3, -0.1, 0.05, psi + 2.0 * math.pi)
        want = euler_state(*args)
        assert _compiled_euler_state(*args) == want
        assert abs(want[2] - (psi + 2.0 * math.pi)) < 1e-9  # unwrapped next to psi_before
        assert abs(want[0] - phi) < 1e-9 and abs(want[1] - theta) < 1e-9


@njit
def _compiled_lag(k, acting, command):  # type: ignore[no-untyped-def]
    return rotors.lagged(k, acting, command)


def test_compiled_rotor_lag_is_the_interpreted_one() -> None:
    acting, command = (100.0, 200.0, 300.0, 400.0), (410.0, 190.0, 0.0, 400.0)
    want = rotors.lagged(0.3, acting, command)
    assert _compiled_lag(0.3, acting, command) == want
    assert want[0] == 100.0 + 0.3 * 310.0 and want[3] == 400.0


@njit
def _compiled_write(ctrl, qfrc, spin, acting, kfd, kfa, vel, pqr, torque, fz, wind):  # type: ignore[no-untyped-def]
    mujoco_io.write_inputs(ctrl, qfrc, 0, spin, acting, kfd, kfa, vel, pqr, torque, fz, wind)


def test_compiled_mujoco_write_is_the_interpreted_one() -> None:
    args = (
        (-1.0, 1.0, -1.0, 1.0),
        (400.0, 0.0, -3.0, 900.0),
        (0.1, 0.2, 0.3),
        (0.01, 0.02, 0.03),
        (1.0, -2.0, 0.5),
        (0.4, -0.3, 2.0),
        (0.01, 0.0, -0.02),
        1.5,
        (0.0, 0.0, 0.0),
    )
    want_ctrl, want_qfrc = np.zeros(8), np.zeros(6)
    mujoco_io.write_inputs(memoryview(want_ctrl), memoryview(want_qfrc), 0, *args)
    ctrl, qfrc = np.zeros(8), np.zeros(6)
    _compiled_write(ctrl, qfrc, *args)
    assert ctrl.tolist() == want_ctrl.tolist() and qfrc.tolist() == want_qfrc.tolist()
    assert want_ctrl[4] == -20.0 and want_ctrl[5] == 0.0  # spin: signed speed, 0 below 0
    assert want_qfrc[2] == -0.3 * 0.5 + 1.5  # drag plus the z force


def test_the_analytic_kernel_compiles_once_for_every_kind_of_block() -> None:
    from btsmc.batch import run_batch
    from btsmc.batch.analytic import advance

    base = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
    noisy = [{"channel": "phi", "type": "noise", "std": 0.02}]
    plain = scenario_with(base, {"duration": 0.01, "plant": "analytic"})
    pushed = scenario_with(base, {"duration": 0.01, "plant": "analytic", "disturbances": noisy})
    gusty = {"mean": [3.0, 0.0, 0.0], "turbulence": {"intensity": "light"}}
    windy = scenario_with(base, {"duration": 0.01, "plant": "analytic", "wind": gusty})
    for controller in ("btsmc", "pid"):
        c = {"controller.type": controller}
        run_batch([scenario_with(base, {"duration": 0.01, "plant": "analytic", **c})])
    run_batch([plain, pushed], keep=("t", "x"))
    run_batch([plain, windy])
    run_batch([plain], keep=())
    assert len(advance.signatures) == 1, advance.signatures
