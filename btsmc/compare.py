"""The analytic model against rigid-body physics (issue 5): open-loop replay and closed-loop runs.

Open loop: the closed-loop run of a scenario on one plant records the w_i^2 [rad^2/s^2] it
applied at every control step (under `ideal` actuation these are (u1..u4) through Eq. 10, one to
one, negative values included); the other plant is then stepped with exactly that sequence, held
over each control period as sim.py holds it (ZOH), with the scenario's disturbances, from the
same initial state and hover rotor speeds as sim.py starts a run. Per channel (phi, theta, psi
[rad], z, x, y [m]) it reports the largest and the RMS difference of the two trajectories and the
first time the difference exceeds a threshold.

Closed loop: the same scenario, controller and actuation on both plants, metrics side by side.

Effects (docs/analytic-vs-mujoco.md): the same recorded sequence replayed on plant variants that
differ by one modelling choice each (AnalyticPlant's gyro_sign, friction, euler_as_body_rates;
MujocoPlant's spin_rotors), so every difference between Eq. 12-13 and the rigid body is measured
on its own.

Disturbances replay exactly, noise included: the replay draws the scenario's DisturbanceSet once
per physics step from the same seed, as sim.py does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from btsmc import CHANNELS
from btsmc.health import HealthError, check_state
from btsmc.plants import AnalyticPlant, MujocoPlant, Plant
from btsmc.recorders.base import Recorder, RunInfo, RunSummary, Sample
from btsmc.recorders.memory import MemoryRecorder
from btsmc.registry import PLANTS as PLANT_REGISTRY
from btsmc.scenario import LogSpec, Scenario
from btsmc.sim import CHUNK_STEPS, RunResult, simulate
from btsmc.vehicle import load_model, vehicle_from_model

DIVERGENCE_CHANNELS = ("phi", "theta", "psi", "z", "x", "y")
"""Compared outputs: the controlled channels [rad, rad, rad, m] and the uncontrolled x, y [m]."""
DEFAULT_THRESHOLD = 0.01
"""|difference| whose first crossing is reported [rad on angles, m on z, x, y]"""


PLANTS = PLANT_REGISTRY.names()


def other_plant(name: str) -> str:
    """'analytic' for 'mujoco' and the other way round."""
    return PLANTS[1] if name == PLANTS[0] else PLANTS[0]


# --- recording and replaying -------------------------------------------------------------------


class ReplayRecorder(MemoryRecorder):
    """A MemoryRecorder that also keeps the applied w_i^2 [rad^2/s^2] of every sample (n, 4)."""

    def start(self, info: RunInfo) -> None:
        super().start(info)
        self.omega_sq = np.zeros((info.n_samples, 4))

    def record(self, sample: Sample) -> None:
        i = self.n
        super().record(sample)
        if self.n > i:
            self.omega_sq[i] = sample.mix.omega_sq

    def close(self, summary: RunSummary) -> None:
        super().close(summary)
        self.omega_sq = self.omega_sq[: self.n]

    def outputs(self) -> np.ndarray:
        """(n, 6) in DIVERGENCE_CHANNELS order."""
        return np.column_stack([self.x, self.position[:, :2]])


def every_control_step(scenario: Scenario) -> Scenario:
    """The scenario with its log rate lifted, so that every control step is recorded (the
    replay needs each applied command)."""
    spec = scenario.spec.model_copy(update={"log": LogSpec(dir=scenario.spec.log.dir)})
    return Scenario(spec, scenario.path, scenario.text, scenario.controller_params)


def build_plant(name: str, scenario: Scenario, **options: Any) -> Plant:
    """The plant `name` for the scenario's model, time step and actuation, with keyword options
    of AnalyticPlant (gyro_sign, friction, euler_as_body_rates) or MujocoPlant (spin_rotors)."""
    model = load_model(scenario.model_path)
    if name == "mujoco":
        return MujocoPlant(
            model, scenario.timestep_s, ideal=scenario.actuation == "ideal", **options
        )
    if name == "analytic":
        vehicle = vehicle_from_model(model, scenario.model_path)
        return AnalyticPlant(vehicle, scenario.timestep_s, **options)
    raise ValueError(f"unknown plant {name!r} (expected one of: {', '.join(PLANTS)})")


@dataclass
class Replay:
    """A plant's response to a recorded command sequence: outputs (n, 6) at the control times t
    (the state before each command acts, as the recorders see it), and how the replay ended."""

    t: np.ndarray
    outputs: np.ndarray
    status: str = "ok"
    message: str = ""


def replay(
    scenario: Scenario,
    plant: Plant,
    omega_sq: np.ndarray,
    should_stop: Callable[[], bool] | None = None,
) -> Replay:
    """Step `plant` through the recorded w_i^2 (one row per control step) open loop.

    A runaway (non-finite or past health.py's bounds) ends the replay early with status
    'failed', `should_stop()` (checked every CHUNK_STEPS steps) with 'interrupted'; what was
    replayed up to then is kept."""
    disturbances = scenario.disturbances()
    hover = plant.vehicle.hover_speed_rad_s
    state = plant.reset(scenario.initial_state(), (hover, hover, hover, hover))
    dt = scenario.timestep_s
    sub = scenario.control_substeps
    commands = [tuple(row) for row in np.asarray(omega_sq, dtype=float).tolist()]
    n_steps = min(scenario.n_steps, len(commands) * sub)
    out = np.zeros((len(commands), 6))
    t_out = np.zeros(len(commands))
    status, message, k = "ok", "", 0
    w = commands[0] if commands else (0.0, 0.0, 0.0, 0.0)
    try:
        for n in range(n_steps):
            t = n * dt
            if n % sub == 0:
                k = n // sub
                t_out[k] = t
                px, py, _ = state.position
                out[k] = (state.phi, state.theta, state.psi, state.z, px, py)
                w = commands[k]
                k += 1
            state = plant.step(w, disturbances(t))  # type: ignore[arg-type]
            check_state(state)
            if should_stop is not None and n % CHUNK_STEPS == 0 and should_stop():
                status, message = "interrupted", "stopped by a signal"
                break
    except HealthError as exc:
        status, message = "failed", str(exc)
    return Replay(t_out[:k], out[:k], status, message)


# --- divergence --------------------------------------------------------------------------------


def divergence(
    t: np.ndarray, a: np.ndarray, b: np.ndarray, threshold: float = DEFAULT_THRESHOLD
) -> dict[str, dict[str, float | None]]:
    """Per channel of DIVERGENCE_CHANNELS: max |a - b|, RMS of a - b over the common samples, and
    t_exceed, the first time [s] |a - b| > threshold (None if never)."""
    n = min(len(t), len(a), len(b))
    diff = np.abs(a[:n] - b[:n])
    out: dict[str, dict[str, float | None]] = {}
    for i, c in enumerate(DIVERGENCE_CHANNELS):
        d = diff[:, i]
        over = np.flatnonzero(d > threshold)
        out[c] = {
            "max_abs": float(d.max()) if n else 0.0,
            "rms": float(math.sqrt(float(np.mean(d * d)))) if n else 0.0,
            "t_exceed": float(t[over[0]]) if over.size else None,
        }
    return out


def rmse_relative_difference(
    analytic: dict[str, dict[str, float]], mujoco: dict[str, dict[str, float]]
) -> dict[str, float]:
    """|RMSE_mujoco - RMSE_analytic| / RMSE_analytic per channel (the paper's model as the base)."""
    out = {}
    for c in CHANNELS:
        a, m = analytic["rmse"][c], mujoco["rmse"][c]
        out[c] = abs(m - a) / a if a > 0.0 else (0.0 if m == 0.0 else math.inf)
    return out


# --- the comparison ----------------------------------------------------------------------------


@dataclass
class OpenLoop:
    """Commands recorded in closed loop on `source`, replayed open loop on `target`."""

    source: str
    target: str
    replayed: str
    """'omega_sq' (rotors actuation) or 'u' (ideal: w_i^2 stand one to one for u1..u4)"""
    threshold: float
    t: np.ndarray
    source_outputs: np.ndarray
    target_outputs: np.ndarray
    status: str
    message: str

    @property
    def difference(self) -> np.ndarray:
        n = len(self.target_outputs)
        return self.target_outputs - self.source_outputs[:n]

    def divergence(self) -> dict[str, dict[str, float | None]]:
        return divergence(self.t, self.target_outputs, self.source_outputs, self.threshold)

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "source": self.source,
            "replayed": self.replayed,
            "status": self.status,
            "samples": len(self.t),
            "duration_s": float(self.t[-1]) if len(self.t) else 0.0,
            "threshold": self.threshold,
            "divergence": self.divergence(),
        }
        if self.message:
            out["message"] = self.message
        return out


@dataclass
class Comparison:
    """Both plants on one scenario: closed-loop runs, open-loop replays, and the MCAP log."""

    scenario: Scenario
    closed_loop: dict[str, RunResult]
    recordings: dict[str, ReplayRecorder]
    open_loop: dict[str, OpenLoop]
    """keyed by the plant that replayed the other plant's commands"""
    wall_s: float = 0.0
    log: str | None = None
    logs: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> str:
        states = {r.status for r in self.closed_loop.values()}
        states |= {o.status for o in self.open_loop.values() if o.status == "interrupted"}
        if len(self.closed_loop) < len(PLANTS):
            states.add("interrupted")
        return (
            "ok" if states == {"ok"} else ("interrupted" if "interrupted" in states else "failed")
        )

    @property
    def exit_code(self) -> int:
        return max((r.exit_code for r in self.closed_loop.values()), default=0)

    def rmse_relative_difference(self) -> dict[str, float]:
        return rmse_relative_difference(
            self.closed_loop["analytic"].metrics, self.closed_loop["mujoco"].metrics
        )

    def closed_loop_divergence(self) -> dict[str, dict[str, float | None]]:
        """The two closed-loop trajectories' difference per channel (mujoco minus analytic)."""
        a, m = self.recordings["analytic"], self.recordings["mujoco"]
        threshold = next(iter(self.open_loop.values())).threshold if self.open_loop else 0.01
        return divergence(a.t, m.outputs(), a.outputs(), threshold)

    def as_json(self) -> dict[str, Any]:
        closed = {}
        for name, r in self.closed_loop.items():
            closed[name] = {
                "status": r.status,
                "steps": r.steps,
                "wall_s": round(r.wall_s, 6),
                "metrics": r.metrics,
                **({"message": r.message} if r.message else {}),
            }
        s = self.scenario
        return {
            "scenario": s.name,
            "actuation": s.actuation,
            "controller": s.controller,
            "status": self.status,
            "log": self.log,
            "wall_s": round(self.wall_s, 6),
            "open_loop": {name: o.as_json() for name, o in self.open_loop.items()},
            "closed_loop": closed,
            "rmse_relative_difference": _finite(self.rmse_relative_difference()),
            "closed_loop_divergence": self.closed_loop_divergence(),
            **({"logs": self.logs} if len(self.logs) > 1 else {}),
            **self.extra,
        }


def _finite(values: dict[str, float]) -> dict[str, float | None]:
    return {k: (v if math.isfinite(v) else None) for k, v in values.items()}


ProgressFactory = Callable[[str, int], Any]
"""progress(label, total) -> a context manager yielding an update(done) callback or None"""


def compare(
    scenario: Scenario,
    log_recorders: Callable[[str], Sequence[Recorder]] | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Comparison:
    """Run `scenario` in closed loop on both plants (with its own controller and actuation; apply
    `Scenario.with_overrides` first to change them), then replay each run's commands open loop on
    the other plant.

    `log_recorders(plant)` gives the extra recorders (an MCAP writer) for that plant's run.
    `should_stop()` ends the comparison early (status 'interrupted', parts missing).
    """
    import time

    wall0 = time.perf_counter()
    base = every_control_step(scenario)
    closed: dict[str, RunResult] = {}
    recordings: dict[str, ReplayRecorder] = {}
    for name in PLANTS:
        s = base.with_overrides(plant=name)
        rec = ReplayRecorder()
        extra = list(log_recorders(name)) if log_recorders is not None else []
        closed[name] = simulate(s, [rec, *extra], progress=progress, should_stop=should_stop)
        recordings[name] = rec
        if closed[name].status == "interrupted":
            break
    open_loop = {}
    for target in PLANTS if len(closed) == len(PLANTS) else ():
        source = other_plant(target)
        rec = recordings[source]
        plant = build_plant(target, base)
        r = replay(base, plant, rec.omega_sq, should_stop)
        open_loop[target] = OpenLoop(
            source=source,
            target=target,
            replayed="u" if scenario.actuation == "ideal" else "omega_sq",
            threshold=threshold,
            t=r.t,
            source_outputs=rec.outputs(),
            target_outputs=r.outputs,
            status=r.status,
            message=r.message,
        )
    return Comparison(
        scenario=base,
        closed_loop=closed,
        recordings=recordings,
        open_loop=open_loop,
        wall_s=time.perf_counter() - wall0,
    )


# --- effects, one at a time --------------------------------------------------------------------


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
            plant = build_plant(name, base, **dict(options))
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


def figure_path(directory: Path, scenario: Scenario, what: str) -> Path:
    """docs/figures-style name: compare-<scenario>-<what>.png."""
    return directory / f"compare-{scenario.name}-{what}.png"


def rotor_limits(
    comp: Comparison, should_stop: Callable[[], bool] | None = None
) -> dict[str, dict[str, Any]]:
    """The rotor limits (w_i^2 in [0, w_max^2], SPEC.md Part A.2), which Eq. 12-13 does not have:
    the scenario is flown in closed loop under the other actuation as well, on both plants, and
    per plant the RMSE under `rotors` and `ideal` and the share of samples with a saturated rotor
    are reported."""
    scenario = comp.scenario
    other = "ideal" if scenario.actuation == "rotors" else "rotors"
    out: dict[str, dict[str, Any]] = {}
    for name in PLANTS:
        rec = ReplayRecorder()
        run = simulate(
            scenario.with_overrides(plant=name, actuation=other), [rec], should_stop=should_stop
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
    from btsmc.vehicle import SPIN_ACTUATORS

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
        "rmse_relative_difference_at_rest": _finite(
            rmse_relative_difference(analytic, run.metrics)
        ),
    }
