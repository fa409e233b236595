"""Numeric health in process: each bound names its channel, and a MuJoCo or analytic plant's
numeric failure is a fault of that instance alone.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from btsmc.health import (
    MAX_POSITION_M,
    MAX_RATE_RAD_S,
    MAX_SPEED_M_S,
    MAX_YAW_RAD,
    HealthError,
    check_state,
)
from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState
from btsmc.plants.mujoco_plant import MujocoPlant
from btsmc.state import Disturbance, State
from btsmc.vehicle import DEFAULT_MODEL

DT = 0.001


def _state(**kw: float) -> State:
    values = dict.fromkeys(
        ("phi", "theta", "psi", "phi_rate", "theta_rate", "psi_rate", "z", "z_rate"), 0.0
    )
    values.update(kw)
    return State(
        t=1.25,
        **values,
        position=(0.0, 0.0, values["z"]),
        velocity=(0.0, 0.0, values["z_rate"]),
        quat_xyzw=(0.0, 0.0, 0.0, 1.0),
        body_rates=(0.0, 0.0, 0.0),
        rotor_speeds=(0.0, 0.0, 0.0, 0.0),
    )


BOUNDS = {
    "phi_rate": MAX_RATE_RAD_S,
    "theta_rate": MAX_RATE_RAD_S,
    "psi_rate": MAX_RATE_RAD_S,
    "psi": MAX_YAW_RAD,
    "z": MAX_POSITION_M,
    "z_rate": MAX_SPEED_M_S,
}


@pytest.mark.parametrize("channel", list(BOUNDS))
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_each_bound_names_its_channel(channel: str, sign: float) -> None:
    bound = BOUNDS[channel]
    check_state(_state(**{channel: sign * bound * 0.999}))  # inside: fine
    with pytest.raises(HealthError, match=rf"^t=1\.250000 s: {channel} ran away: "):
        check_state(_state(**{channel: sign * bound}))


@pytest.mark.parametrize("channel", ["phi", "theta", "psi", "phi_rate", "z", "z_rate"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_names_its_channel(channel: str, value: float) -> None:
    with pytest.raises(HealthError, match=rf"^t=1\.250000 s: {channel} is not finite"):
        check_state(_state(**{channel: value}))


def test_angles_are_not_bounded_only_finite() -> None:
    check_state(_state(phi=1e6, theta=-1e6))


def _mujoco_plant() -> tuple[MujocoPlant, float]:
    plant = MujocoPlant.from_path(str(DEFAULT_MODEL), DT)
    hover = plant.vehicle.hover_speed_rad_s
    plant.reset(InitialState(), (hover,) * 4)
    return plant, hover * hover


def test_mujoco_bad_ctrl_is_a_fault_and_mujoco_stays_quiet(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    plant, w2 = _mujoco_plant()
    still = Disturbance((0.0, 0.0, 0.0), 0.0)
    plant.step((w2, w2, w2, w2), still)  # healthy
    with pytest.raises(HealthError, match=r"^t=0\.002000 s: ctrl: .*actuator rotor3"):
        plant.step((w2, w2, math.nan, w2), still)
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")  # MuJoCo's own warning text is not printed ...
    assert list(tmp_path.iterdir()) == []  # ... nor written to MUJOCO_LOG.TXT


def test_mujoco_bad_qacc_is_a_fault_not_a_silent_reset(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    plant, w2 = _mujoco_plant()
    for _ in range(3):
        plant.step((w2, w2, w2, w2), Disturbance((0.0, 0.0, 0.0), 0.0))
    with pytest.raises(HealthError, match=r"^t=0\.004000 s: qacc: .*dof \d+ \(joint "):
        plant.step((w2, w2, w2, w2), Disturbance((0.0, 1e300, 0.0), 0.0))
    assert list(tmp_path.iterdir()) == []


def test_a_new_plant_after_a_fault_starts_healthy() -> None:
    plant, w2 = _mujoco_plant()
    with pytest.raises(HealthError):
        plant.step((w2, w2, w2, w2), Disturbance((1e300, 0.0, 0.0), 0.0))
    again, _ = _mujoco_plant()
    state = again.step((w2, w2, w2, w2), Disturbance((0.0, 0.0, 0.0), 0.0))
    check_state(state)


def test_analytic_overflow_is_a_fault(vehicle) -> None:  # type: ignore[no-untyped-def]
    plant = AnalyticPlant(vehicle, DT)
    hover = vehicle.hover_speed_rad_s
    plant.reset(InitialState(), (hover,) * 4)
    with pytest.raises(HealthError, match=r"^t=0\.001000 s: theta_rate"):
        check_state(plant.step((hover**2,) * 4, Disturbance((0.0, 1e300, 0.0), 0.0)))


def test_mujoco_warnings_are_each_instances_own(capfd: pytest.CaptureFixture[str]) -> None:
    """A fault in one MjData ends that plant's run only: the other plant in the same process
    (compare flies two) reads its own counters and goes on, quietly."""
    sick, w2 = _mujoco_plant()
    well, _ = _mujoco_plant()
    still = Disturbance((0.0, 0.0, 0.0), 0.0)
    with pytest.raises(HealthError, match=r"ctrl: .*actuator rotor2"):
        sick.step((w2, math.nan, w2, w2), still)
    for _ in range(3):
        well.step((w2, w2, w2, w2), still)  # no HealthError, nothing printed
    assert capfd.readouterr() == ("", "")
    assert math.isfinite(well.state.z)
