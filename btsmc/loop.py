"""The loop: `build` assembles a run's parts, `run` is the only code that knows their order.

Before the first step: the controller's `reset()` (every run, on every engine: docs/controllers.md).
Per physics step n (t = n * timestep):
  every control period: read state -> reference -> command (controller -> mixer, or a recorded
                        w_i^2) -> the realised u back to the controller when the mixer gave
                        something up (anti-windup) -> metrics -> record (at the log rate) ->
                        flight envelope (a vehicle outside it is `lost`: exit 3)
  every step:           disturbance -> plant step (command held, ZOH) -> numeric health check

A rig holds one vehicle. The batched engine (btsmc/batch) steps many rigs' worth of vehicles
together with the same order of things and the same parts: references, disturbances (with the
same seeded draws), mixer, controller law and metrics.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from btsmc.controllers import make_controller
from btsmc.controllers.base import Controller
from btsmc.controllers.params import ControllerParams
from btsmc.envelope import Envelope
from btsmc.errors import BtsmcError, RunError
from btsmc.health import HealthError, check_state
from btsmc.metrics import RunMetrics
from btsmc.mixer import Mixer, MixerOutput
from btsmc.plants import make_plant
from btsmc.plants.base import Plant
from btsmc.position.metrics import new_position_accumulator, position_accumulate, position_result
from btsmc.position.outer import PositionLoop, position_loop, sampled_path
from btsmc.recorders.base import Recorder, RunInfo, RunSummary, Sample
from btsmc.scenario import Scenario
from btsmc.sensing.pipeline import Sensing, make_sensing
from btsmc.signals import DisturbanceSet, ReferenceSet
from btsmc.state import NO_DISTURBANCE, Disturbance, Reference
from btsmc.vehicle import Vehicle
from btsmc.wind.field import WindField

_ZEROS = (0.0, 0.0, 0.0, 0.0)
_new = tuple.__new__

CHUNK_STEPS = 2000
"""physics steps between checks of the stop flag and progress updates"""


class RunStopped(BtsmcError):
    """Raised inside the loop when the caller asks the run to stop (a signal)."""


def stopped_outcome(should_stop: Callable[[], bool] | None) -> tuple[str, str, int]:
    """(status, message, exit status) of a run that `should_stop` stopped (RunStopped): its
    `exit_code` and `reason` when it has them (btsmc/cli/signals.py), else 130."""
    message = getattr(should_stop, "reason", "") or "stopped by a signal"
    return "interrupted", message, getattr(should_stop, "exit_code", 130)


def raised_outcome(exc: BaseException) -> tuple[str, str, int]:
    """(status, message, exit status) of a run that raised `exc` and passes it on: Ctrl-C or
    SIGTERM's exception (cli/signals.py) is `interrupted` (the log's summary says the run did
    not finish), anything else (a bug) `failed`."""
    status = "failed" if isinstance(exc, Exception) else "interrupted"
    exit_code = getattr(exc, "exit_code", 130 if isinstance(exc, KeyboardInterrupt) else 1)
    message = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    return status, message, exit_code


class VehicleLost(RunError):
    """Raised inside the loop when the vehicle leaves the flight envelope; its text is the one
    line that says when and why (btsmc/envelope.py)."""


class ControllerFailed(RunError):
    """Raised inside the loop when a controller from outside btsmc raises in `reset`,
    `__call__` or `realised`: the run ends with status `failed` (exit 3), its text the one line
    naming the controller's class and the exception. A built-in's exception is btsmc's own bug
    and goes on up (exit 1)."""


def _controller_error(controller: Controller, method: str, t: float, exc: Exception) -> Exception:
    """What a controller's exception becomes (ControllerFailed, or itself for a built-in)."""
    cls = type(controller)
    if cls.__module__ == "btsmc" or cls.__module__.startswith("btsmc."):
        return exc
    said = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    return ControllerFailed(
        f"controller {cls.__module__}.{cls.__qualname__} raised in {method} at t={t:.6g} s: "
        f"{said.splitlines()[0]}"
    )


@dataclass
class RunResult:
    """The outcome of one run: the `btsmc run --json` object, plus what the caller may need."""

    scenario: str
    plant: str
    actuation: str
    controller: str
    status: str
    steps: int
    wall_s: float
    metrics: dict[str, dict[str, float]]
    log: str | None = None
    message: str = ""
    exit_code: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, scenario: Scenario, **outcome: Any) -> RunResult:
        """The result of a run of `scenario`: its name, plant, actuation and controller, and
        the outcome's fields (status, steps, wall_s, metrics, ...)."""
        return cls(
            scenario=scenario.name,
            plant=scenario.plant,
            actuation=scenario.actuation,
            controller=scenario.controller,
            **outcome,
        )

    @classmethod
    def summarised(cls, scenario: Scenario, summary: RunSummary, **extra: Any) -> RunResult:
        """The result of a run of `scenario` that ended as `summary` (what its recorders were
        told), with `extra` (more `--json` keys)."""
        return cls.of(
            scenario,
            status=summary.status,
            steps=summary.steps,
            wall_s=summary.wall_s,
            metrics=summary.metrics,
            message=summary.message,
            exit_code=summary.exit_code,
            extra=extra,
        )

    def as_json(self) -> dict[str, Any]:
        """The run as `btsmc run --json` prints it (docs/commands.md)."""
        return {
            "scenario": self.scenario,
            "plant": self.plant,
            "actuation": self.actuation,
            "controller": self.controller,
            "status": self.status,
            "log": self.log,
            "steps": self.steps,
            "wall_s": round(self.wall_s, 6),
            "metrics": self.metrics,
            **({"message": self.message} if self.message else {}),
            **self.extra,
        }


# --- command sources ---------------------------------------------------------------------------


@dataclass
class ControllerCommand:
    """Closed loop: the controller's (u1..u4), turned into w_i^2 by the mixer (Eq. 11)."""

    controller: Controller
    mixer: Mixer


@dataclass
class RecordedCommand:
    """Open loop: recorded w_i^2 [rad^2/s^2], one row per control step, applied as they are.

    The run ends when the rows run out. `u` is what each row produces through Eq. 10."""

    omega_sq: np.ndarray

    def outputs(self, mixer: Mixer) -> list[MixerOutput]:
        """Each row as the mixer's output (nothing saturated, nothing given up)."""
        rows = [tuple(r) for r in np.asarray(self.omega_sq, dtype=float).tolist()]
        none = (False, False, False, False)
        return [
            MixerOutput(
                w,  # type: ignore[arg-type]
                tuple(math.sqrt(x) if x > 0.0 else 0.0 for x in w),  # type: ignore[arg-type]
                mixer.to_u(w),  # type: ignore[arg-type]
                none,
                _ZEROS,
            )
            for w in rows
        ]


CommandSource = ControllerCommand | RecordedCommand


# --- the rig -----------------------------------------------------------------------------------


@dataclass
class Rig:
    """Everything one run needs, assembled: what `run` steps."""

    scenario: Scenario
    plant: Plant
    mixer: Mixer
    command: CommandSource
    references: ReferenceSet
    disturbances: DisturbanceSet
    envelope: Envelope = field(default_factory=Envelope)
    position: PositionLoop | None = None
    """the position loop that sets the inner references (references.position), or None"""
    sensing: Sensing | None = None
    """the sensors and estimator between the plant and the controller (docs/sensing.md);
    None: the controller reads the true state"""
    wind: WindField | None = None
    """the wind on the drag (docs/wind.md); None: still air"""

    @property
    def vehicle(self) -> Vehicle:
        return self.plant.vehicle

    @property
    def controller(self) -> Controller | None:
        return self.command.controller if isinstance(self.command, ControllerCommand) else None

    @property
    def diagnostic_names(self) -> tuple[str, ...]:
        c = self.controller
        return c.diagnostic_names if c is not None else ()


def build(
    scenario: Scenario,
    *,
    plant: Plant | None = None,
    controller: Controller | None = None,
    model: Any = None,
    controller_vehicle: Vehicle | None = None,
    command: RecordedCommand | None = None,
) -> Rig:
    """Assemble the scenario's plant, controller, mixer, references and disturbances.

    `plant`, `controller`: objects a caller built, flown instead of the scenario's. `model`: a
    compiled MjModel to fly instead of the scenario's model file (a sweep's edited vehicle).
    `controller_vehicle`: the vehicle the controller's nominal model is built from (default: the
    plant's own), so that a sweep can hold the controller to the nominal vehicle while the plant
    varies. `command`: recorded w_i^2 to replay open loop instead of a controller.
    """
    if plant is None:
        plant = make_plant(scenario, model=model)
    vehicle = plant.vehicle
    # the controller's tuning follows the actuation unless the scenario names one
    params = scenario.controller_params.for_actuation(scenario.actuation)
    mixer = Mixer(
        vehicle,
        params.yaw_convention,
        limits=scenario.actuation == "rotors",
        allocation=scenario.allocation,  # type: ignore[arg-type]
    )
    source: CommandSource
    if command is not None:
        source = command
    else:
        if controller is None:
            controller = make_controller(
                scenario.controller,
                params,
                controller_vehicle if controller_vehicle is not None else vehicle,
                scenario.control_period_s,
            )
        source = ControllerCommand(controller, mixer)
    return Rig(
        scenario,
        plant,
        mixer,
        source,
        scenario.references(),
        scenario.disturbances(),
        Envelope(scenario.limits),
        position_loop(scenario, controller_vehicle if controller_vehicle is not None else vehicle),
        make_sensing(scenario, vehicle.gravity_m_s2),
        scenario.wind(),
    )


def run_info(
    scenario: Scenario,
    diagnostic_names: tuple[str, ...],
    vehicle: dict,
    params: ControllerParams | None = None,
) -> RunInfo:
    """What the recorders are told before the first step; `params`: the controller's parameters
    as flown (the tuning resolved for the actuation), default the scenario's."""
    sub = scenario.control_substeps
    log_sub = scenario.log_substeps
    n_control = math.ceil(scenario.n_steps / sub)
    return RunInfo(
        scenario=scenario.name,
        plant=scenario.plant,
        actuation=scenario.actuation,
        controller=scenario.controller,
        seed=scenario.seed,
        duration_s=scenario.duration_s,
        timestep_s=scenario.timestep_s,
        control_period_s=scenario.control_period_s,
        sample_period_s=scenario.control_period_s * log_sub,
        n_samples=math.ceil(n_control / log_sub),
        diagnostic_names=diagnostic_names,
        scenario_text=scenario.text,
        scenario_path=str(scenario.path) if scenario.path else None,
        controller_params=(params or scenario.controller_params).resolved(),
        vehicle=vehicle,
        position_path=sampled_path(scenario.position_path, scenario.duration_s),
        sensing=scenario.spec.sensors is not None,
        wind=scenario.spec.wind is not None,
    )


# --- the loop ----------------------------------------------------------------------------------


def run(
    rig: Rig,
    recorders: Sequence[Recorder] = (),
    *,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> RunResult:
    """Step `rig` to the scenario's end (or to a numeric fault, or until `should_stop()`).

    `progress(n)` is told of every CHUNK_STEPS physics steps done. Recorders are started before
    the first step and always closed, whatever ends the run.
    """
    wall0 = time.perf_counter()
    scenario, plant, mixer = rig.scenario, rig.plant, rig.mixer
    vehicle = plant.vehicle
    controller = rig.controller
    references, disturbances = rig.references, rig.disturbances
    metrics = RunMetrics(scenario)
    info = run_info(
        scenario,
        rig.diagnostic_names,
        vehicle.as_dict(),
        controller.params if controller is not None else None,
    )
    started: list[Recorder] = []
    status, message, exit_code = "ok", "", 0
    steps = 0
    position_acc: list[float] | None = None
    position_acc_add = position_accumulate
    try:
        for rec in recorders:
            rec.start(info)
            started.append(rec)
        if controller is not None:  # the contract: reset before the first step of every run
            try:
                controller.reset()
            except Exception as exc:
                raise _controller_error(controller, "reset", 0.0, exc) from exc
        hover = vehicle.hover_speed_rad_s
        state = plant.reset(scenario.initial_state(), (hover, hover, hover, hover))
        dt = scenario.timestep_s
        sub = scenario.control_substeps
        log_sub = scenario.log_substeps
        n_steps = scenario.n_steps
        recorded: list[MixerOutput] | None = None
        if isinstance(rig.command, RecordedCommand):
            recorded = rig.command.outputs(mixer)
            n_steps = min(n_steps, len(recorded) * sub)
        diagnostics = controller.diagnostics if controller is not None else []
        record = [r.record for r in started]
        record_one = record[0] if len(record) == 1 else None  # the common case, called directly
        # one Sample for the whole run, its fields overwritten at each logged step (recorders
        # copy what they keep: btsmc/recorders/base.py)
        sample = Sample(
            0.0,
            state,
            Reference(_ZEROS, _ZEROS, _ZEROS),
            _ZEROS,
            mixer(_ZEROS),
            NO_DISTURBANCE,
            diagnostics,
        )
        control_count = 0
        omega_sq = (0.0, 0.0, 0.0, 0.0)
        # the per-step path: bound methods looked up once (benchmarks/bench_step.py)
        plant_step = plant.step
        add_metrics = metrics.add
        check = check_state
        dist = NO_DISTURBANCE
        disturbed = not disturbances.empty
        wind = rig.wind
        if wind is not None:
            wind.reset()
        # the realised u goes back to the controller only when the mixer gave something up (a
        # run that never saturates never makes the call); the envelope every control step
        realised = controller.realised if controller is not None else None
        outside = rig.envelope.check
        outer = rig.position  # None: the references as they are, the old path exactly
        if outer is not None:
            outer.reset()
            position_acc = new_position_accumulator()
        sensing = rig.sensing  # None: the controller reads the true state
        if sensing is not None:
            sensing.reset()
        seen = state
        for chunk0 in range(0, n_steps, CHUNK_STEPS):
            if should_stop is not None and should_stop():
                raise RunStopped
            for n in range(chunk0, min(chunk0 + CHUNK_STEPS, n_steps)):
                t = n * dt
                # one disturbance value per step: the one the plant gets is the one logged
                # (noise draws one value per step, logging on or off)
                if disturbed:
                    dist = disturbances(t)
                if wind is not None:  # the air's velocity, one value per step (docs/wind.md)
                    dist = _new(Disturbance, (dist[0], dist[1], wind(t)))
                if sensing is not None:  # the sensors and estimator, every physics step
                    seen = sensing(n, state)
                if n % sub == 0:
                    if outer is None:
                        ref = references(t)
                    else:  # the position loop sets phi, theta and z (docs/trajectories.md)
                        ref = outer(t, state)
                        position_acc_add(position_acc, state.position, outer.point)
                    if recorded is None:
                        try:  # (no cost in Python 3.11+ until something raises)
                            # the estimate with sensors (docs/sensing.md), else the truth
                            u = controller(t, state if sensing is None else seen, ref)  # type: ignore[misc]
                        except Exception as exc:
                            raise _controller_error(controller, "__call__", t, exc) from exc  # type: ignore[arg-type]
                        mix = mixer(u)
                    else:
                        mix = recorded[control_count]
                        u = mix.realised_u
                    omega_sq = mix.omega_sq
                    sat = mix.saturated  # mix.any_saturated, without the property call
                    if (sat[0] or sat[1] or sat[2] or sat[3]) and realised is not None:
                        try:
                            realised(mix.realised_u)  # anti-windup (docs/allocation.md)
                        except Exception as exc:
                            raise _controller_error(controller, "realised", t, exc) from exc  # type: ignore[arg-type]
                    add_metrics(
                        t,
                        (state.phi, state.theta, state.psi, state.z),
                        ref.value,
                        u,
                        sat[0] or sat[1] or sat[2] or sat[3],
                    )
                    if record and control_count % log_sub == 0:
                        sample.t = t
                        sample.state = state
                        sample.ref = ref
                        sample.u_cmd = u
                        sample.mix = mix
                        sample.disturbance = dist
                        if outer is not None:
                            sample.position_ref = outer.point
                        if sensing is not None:
                            sample.estimate = seen
                            sample.imu = sensing.imu_reading()
                        if record_one is not None:
                            record_one(sample)
                        else:
                            for rec_fn in record:
                                rec_fn(sample)
                    control_count += 1
                    reason = outside(t, state, ref)  # the flight envelope
                    if reason is not None:
                        raise VehicleLost(reason)
                state = plant_step(omega_sq, dist)
                steps = n + 1
                check(state)
            if progress is not None:
                progress(steps)
    except HealthError as exc:
        status, message, exit_code = "failed", str(exc), 3
    except VehicleLost as exc:  # status `lost`, exit 3, the log closed up to here
        status, message, exit_code = "lost", str(exc), 3
    except ControllerFailed as exc:  # status `failed`, exit 3, the log closed up to here
        status, message, exit_code = "failed", str(exc), 3
    except RunStopped:
        status, message, exit_code = stopped_outcome(should_stop)
    except BaseException as exc:  # Ctrl-C, SIGTERM's exception (cli/signals.py) or a bug:
        status, message, exit_code = raised_outcome(exc)
        raise
    finally:
        wall = time.perf_counter() - wall0
        result = metrics.result()
        if rig.position is not None and position_acc is not None:
            result.update(position_result(position_acc))
        if rig.sensing is not None:  # the estimation errors, only with sensors
            result.update(rig.sensing.metrics())
        summary = RunSummary(status, steps, wall, result, message, exit_code)
        for rec in started:
            rec.close(summary)
    return RunResult.summarised(scenario, summary)
