"""The MJCF carries Table 1, and the analytic model reads the same numbers (one source of truth)."""

from __future__ import annotations

import math

import mujoco
import pytest

from btsmc.dynamics import ModelCoefficients, YawConvention
from btsmc.plants import AnalyticPlant
from btsmc.variants import VariantError, make_variant
from btsmc.vehicle import DEFAULT_MODEL, load_model, load_vehicle

# Table 1 of the paper (docs/model.md#table-1-parameters): the expected values, not a second source
TABLE_1 = {
    "m": 1.4,
    "J": (0.0211, 0.0219, 0.0366),
    "d": 0.225,
    "K_P": 2.9742e-3,
    "C_d": 3.4320e-2,
    "J_r": 2.8365e-5,
    "K_fd": (5.3270e-4, 5.3270e-4, 6.6840e-4),
    "K_fa": (5.3270e-4, 5.3270e-4, 6.6840e-4),
}


def test_mass_and_inertia_equal_table_1(vehicle):
    assert vehicle.mass_kg == pytest.approx(TABLE_1["m"], rel=1e-8)
    for got, want in zip(vehicle.inertia_kgm2, TABLE_1["J"], strict=True):
        assert got == pytest.approx(want, rel=1e-7)


def test_rotor_and_drag_constants_equal_table_1(vehicle):
    assert vehicle.arm_length_m == pytest.approx(TABLE_1["d"], rel=1e-12)
    assert vehicle.thrust_coeff == TABLE_1["K_P"]
    assert vehicle.yaw_drag_coeff == TABLE_1["C_d"]
    assert vehicle.rotor_inertia_kgm2 == TABLE_1["J_r"]
    assert vehicle.translational_drag == TABLE_1["K_fd"]
    assert vehicle.rotational_drag == TABLE_1["K_fa"]
    assert vehicle.yaw_signs == (1.0, -1.0, 1.0, -1.0)
    assert vehicle.gravity_m_s2 == 9.81


def test_mujoco_sees_the_composite_vehicle():
    """The compiled model's own subtree mass is the vehicle mass the analytic plant uses."""
    model = load_model(DEFAULT_MODEL)
    base = model.body("base_link").id
    assert model.body_subtreemass[base] == pytest.approx(TABLE_1["m"], rel=1e-8)


def test_rotor_layout_is_plus_with_full_rank_yaw(vehicle):
    model = load_model(DEFAULT_MODEL)
    positions = [tuple(model.site(f"thrust{i}").pos[:2]) for i in range(1, 5)]
    d = TABLE_1["d"]
    assert positions == [(0.0, -d), (d, 0.0), (0.0, d), (-d, 0.0)]  # right, front, left, rear
    gears = [model.actuator(f"rotor{i}").gear for i in range(1, 5)]
    for gear in gears:
        assert list(gear[:5]) == [0.0, 0.0, TABLE_1["K_P"], 0.0, 0.0]
    assert [math.copysign(1, g[5]) for g in gears] == [1, -1, 1, -1]
    for i in range(1, 5):
        assert model.actuator(f"rotor{i}").ctrlrange[1] == pytest.approx(vehicle.omega_max_rad_s**2)


def test_eq13_coefficients_match_spec_table(vehicle):
    """The f1..f9, b1..b3 table of docs/model.md#control-affine-form-eq-13-14, computed from the MJCF."""
    c = ModelCoefficients.from_vehicle(vehicle, YawConvention.TORQUE)
    expected = {
        "f1": -0.6966825,
        "f2": -2.524645e-2,
        "f3": -1.344313e-3,
        "f4": 0.7077626,
        "f5": -2.432420e-2,
        "f6": 1.295205e-3,
        "f7": -2.185792e-2,
        "f8": -1.826230e-2,
        "f9": -4.774286e-4,
        "b1": 10.663507,
        "b2": 10.273973,
        "b3": 27.322404,
    }
    for name, value in expected.items():
        assert getattr(c, name) == pytest.approx(value, rel=1e-5), name
    paper = ModelCoefficients.from_vehicle(vehicle, YawConvention.PAPER)
    assert paper.b3 == pytest.approx(0.937705, rel=1e-5)


def test_analytic_plant_takes_its_parameters_from_the_mjcf(tmp_path):
    """Change a number in a copy of the MJCF: the analytic plant follows it."""
    text = DEFAULT_MODEL.read_text().replace('mass="1.4"', 'mass="2.0"')
    path = tmp_path / "heavy.xml"
    path.write_text(text)
    from btsmc.vehicle import load_vehicle

    heavy = load_vehicle(path)
    assert heavy.mass_kg == pytest.approx(2.0, rel=1e-8)
    assert AnalyticPlant(heavy, 1e-3).vehicle.mass_kg == heavy.mass_kg


def test_model_opens_in_mujoco():
    model = mujoco.MjModel.from_xml_path(str(DEFAULT_MODEL.parent / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data)
    assert model.nu == 8 and model.nbody == 6


def test_the_motor_time_constant_is_read_from_the_mjcf_and_sweepable():
    """motor_time_constant_s comes from the MJCF's <custom><numeric>; a variant sets it (0 is
    allowed: instantaneous), a negative one is refused."""
    assert load_vehicle(DEFAULT_MODEL).motor_time_constant_s == 0.01
    for tau in (0.0, 0.03):
        variant = make_variant(DEFAULT_MODEL, {"motor_time_constant_s": tau})
        assert variant.vehicle.motor_time_constant_s == tau
        assert variant.vehicle.mass_kg == load_vehicle(DEFAULT_MODEL).mass_kg
    with pytest.raises(VariantError, match=">= 0"):
        make_variant(DEFAULT_MODEL, {"motor_time_constant_s": -0.01})
