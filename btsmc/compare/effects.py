"""Effect studies: every difference between Eq. 12-13 and the rigid body, measured on its own.

The same recorded command sequence is replayed on plant variants that differ by one modelling
choice each (AnalyticPlant's gyro_sign, friction, euler_as_body_rates; MujocoPlant's
spin_rotors); the rotor limits and the spinning rotors are measured in closed loop as well
(docs/analytic-vs-mujoco.md). btsmc/compare/study.py's `study` puts them together with the
comparison and the figures (`btsmc compare FILE`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from btsmc.compare.core import (
    COMPARED_PLANTS,
    DEFAULT_THRESHOLD,
    Comparison,
    divergence,
    finite,
    rmse_relative_difference,
)
from btsmc.compare.replay import Replay, ReplayRecorder, every_control_step, replay
from btsmc.plants import make_plant
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import Scenario
from btsmc.simulation import simulate
from btsmc.vehicle import SPIN_ACTUATORS, load_model


@dataclass(frozen=True)
class Effect:
    """One difference between Eq. 12-13 and the rigid body, measured as the open-loop difference
    of two plant variants that differ by it alone (docs/analytic-vs-mujoco.md)."""

    key: str
    title: str
    a: tuple[str, tuple[tuple[str, Any], ...]]
    b: tuple[str, tuple[tuple[str, Any], ...]]


_PAPER: tuple[tuple[str, Any], ...] = ()
_RIGID_PHYSICAL = (
    ("gyro_sign", "physical"),
    ("friction", "signed"),
    ("euler_as_body_rates", False),
)
_RIGID_NO_GYRO = (("gyro_sign", "none"), ("friction", "signed"), ("euler_as_body_rates", False))

EFFECTS: tuple[Effect, ...] = (
    Effect(
        "euler-rates",
        "Euler rates as body rates (Eq. 3 dropped)",
        ("analytic", (("gyro_sign", "physical"), ("friction", "signed"))),
        ("analytic", _RIGID_PHYSICAL),
    ),
    Effect(
        "gyro-sign",
        "gyroscopic sign (erratum 2)",
        ("analytic", _PAPER),
        ("analytic", (("gyro_sign", "physical"),)),
    ),
    Effect(
        "gyroscopic",
        "gyroscopic term itself (J_r Xi-bar, physical sign)",
        ("analytic", _RIGID_NO_GYRO),
        ("analytic", _RIGID_PHYSICAL),
    ),
    Effect(
        "friction",
        "friction: -K x'^2 (paper) against -K x'|x'|",
        ("analytic", _PAPER),
        ("analytic", (("friction", "signed"),)),
    ),
    Effect(
        "rotor-spin",
        "spinning rotors (MuJoCo): spin-up reaction and rotor lag",
        ("analytic", _RIGID_PHYSICAL),
        ("mujoco", ()),
    ),
    Effect(
        "floor",
        "all differences removed: rigid-body analytic vs MuJoCo with rotors at rest",
        ("analytic", _RIGID_NO_GYRO),
        ("mujoco", (("spin_rotors", False),)),
    ),
)


@dataclass
class EffectResult:
    effect: Effect
    t: np.ndarray
    difference: np.ndarray
    """(n, 6): variant b minus variant a"""
    threshold: float
    status: str

    def as_json(self) -> dict[str, Any]:
        n = len(self.difference)
        return {
            "title": self.effect.title,
            "status": self.status,
            "divergence": divergence(
                self.t[:n], self.difference, np.zeros_like(self.difference), self.threshold
            ),
        }


def measure_effects(
    scenario: Scenario,
    omega_sq: np.ndarray,
    threshold: float = DEFAULT_THRESHOLD,
    effects: Sequence[Effect] = EFFECTS,
    should_stop: Callable[[], bool] | None = None,
) -> list[EffectResult]:
    """Replay `omega_sq` on each variant the effects need (each variant once) and difference the
    pairs."""
    base = every_control_step(scenario)
    cache: dict[tuple, Replay] = {}

    def run(variant: tuple[str, tuple[tuple[str, Any], ...]]) -> Replay:
        if variant not in cache:
            name, options = variant
            plant = make_plant(base, name=name, **dict(options))
            cache[variant] = replay(base, plant, omega_sq, should_stop)
        return cache[variant]

    results = []
    for e in effects:
        if should_stop is not None and should_stop():
            break
        ra, rb = run(e.a), run(e.b)
        n = min(len(ra.outputs), len(rb.outputs))
        status = "ok" if ra.status == rb.status == "ok" else "failed"
        if "interrupted" in (ra.status, rb.status):
            status = "interrupted"
        results.append(
            EffectResult(e, ra.t[:n], rb.outputs[:n] - ra.outputs[:n], threshold, status)
        )
    return results


def saturation_fraction(recording: MemoryRecorder) -> float:
    """Share of control samples at which some rotor hit 0 or w_max (rotor limits)."""
    return float(np.mean(recording.saturated)) if len(recording.saturated) else 0.0


def rotor_limits(
    comp: Comparison, should_stop: Callable[[], bool] | None = None
) -> dict[str, dict[str, Any]]:
    """The rotor limits (w_i^2 in [0, w_max^2], docs/model.md), which Eq. 12-13 does not have:
    the scenario is flown in closed loop under the other actuation as well, on both plants, and
    per plant the RMSE under `rotors` and `ideal` and the share of samples with a saturated rotor
    are reported."""
    scenario = comp.scenario
    other = "ideal" if scenario.actuation == "rotors" else "rotors"
    out: dict[str, dict[str, Any]] = {}
    for name in COMPARED_PLANTS:
        rec = ReplayRecorder()
        run = simulate(
            scenario.with_overrides(plant=name, actuation=other),
            recorders=[rec],
            should_stop=should_stop,
        )
        runs = {
            scenario.actuation: (comp.closed_loop[name], comp.recordings[name]),
            other: (run, rec),
        }
        out[name] = {
            "saturation_share_rotors": saturation_fraction(runs["rotors"][1]),
            "rmse_rotors": runs["rotors"][0].metrics["rmse"],
            "rmse_ideal": runs["ideal"][0].metrics["rmse"],
            "status_rotors": runs["rotors"][0].status,
            "status_ideal": runs["ideal"][0].status,
            **{
                f"message_{a}": runs[a][0].message
                for a in ("rotors", "ideal")
                if runs[a][0].message
            },
        }
    return out


def rotor_spin_closed_loop(
    comp: Comparison, should_stop: Callable[[], bool] | None = None
) -> dict[str, Any]:
    """The closed loop on MuJoCo with its rotors held at rest (spin servos' gain zeroed: no
    gyroscopic, no spin-up torque), beside the spinning-rotor run and the analytic run: how much
    of the closed-loop difference the spinning rotors make. The rotors start at hover speed and
    are braked within a few ms; opposite pairs cancel, so the braking leaves no net torque."""
    scenario = comp.scenario
    model = load_model(scenario.model_path)
    for name in SPIN_ACTUATORS:
        model.actuator_gainprm[model.actuator(name).id, 0] = 0.0
    run = simulate(scenario.with_overrides(plant="mujoco"), should_stop=should_stop, model=model)
    at_rest = run.metrics["rmse"]
    analytic = comp.closed_loop["analytic"].metrics
    return {
        "status": run.status,
        "rmse_mujoco_rotors_at_rest": at_rest,
        "rmse_mujoco_spinning": comp.closed_loop["mujoco"].metrics["rmse"],
        "rmse_analytic": analytic["rmse"],
        "rmse_relative_difference_at_rest": finite(rmse_relative_difference(analytic, run.metrics)),
    }
