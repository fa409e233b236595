"""The simulation loop: the only place that knows the order of things (ARCHITECTURE.md).

Per physics step n (t = n * timestep):
  every control period: read state -> reference -> controller -> mixer -> record (at log rate)
  every step:           disturbance -> plant step (command held, ZOH) -> numeric health check
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from btsmc.controllers import make_controller
from btsmc.envelope import Envelope  # wiring: the flight envelope
from btsmc.health import HealthError, check_state
from btsmc.metrics import RunMetrics
from btsmc.mixer import Mixer
from btsmc.plants import make_plant
from btsmc.recorders.base import Recorder, RunInfo, RunSummary, Sample
from btsmc.scenario import Scenario
from btsmc.state import NO_DISTURBANCE, Reference
from btsmc.vehicle import Vehicle

_ZEROS = (0.0, 0.0, 0.0, 0.0)

CHUNK_STEPS = 2000
"""physics steps between checks of the stop flag and progress updates"""


class RunStopped(Exception):
    """Raised inside the loop when the caller asks the run to stop (a signal)."""


class VehicleLost(Exception):
    """wiring: raised inside the loop when the vehicle leaves the flight envelope; its text is
    the one line that says when and why (btsmc/envelope.py)."""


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

    def as_json(self) -> dict[str, Any]:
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


def run_info(
    scenario: Scenario,
    diagnostic_names: tuple[str, ...],
    vehicle: dict,
    params: Any = None,  # wiring: the parameters as resolved for the actuation
) -> RunInfo:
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
    )


def simulate(
    scenario: Scenario,
    recorders: Sequence[Recorder] = (),
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    *,
    model: Any = None,
    controller_vehicle: Vehicle | None = None,
) -> RunResult:
    """Run `scenario` to its end (or to a numeric fault, or until `should_stop()`).

    `progress(n)` is told of every CHUNK_STEPS physics steps done. Recorders are started before
    the first step and always closed, whatever ends the run.

    `model`: a compiled MjModel to fly instead of the scenario's model file (a sweep's edited
    vehicle; both plants take it). `controller_vehicle`: the vehicle the controller's nominal
    model is built from (default: the plant's own), so that a sweep can hold the controller to
    the nominal vehicle while the plant varies.
    """
    wall0 = time.perf_counter()
    plant = make_plant(
        scenario.plant,
        str(scenario.model_path),
        scenario.timestep_s,
        scenario.actuation == "ideal",
        model=model,
    )
    vehicle = plant.vehicle
    # wiring: the controller's tuning follows the actuation unless the scenario names one
    params = scenario.controller_params.for_actuation(scenario.actuation)
    controller = make_controller(
        scenario.controller,
        params,
        controller_vehicle if controller_vehicle is not None else vehicle,
        scenario.control_period_s,
    )
    mixer = Mixer(
        vehicle,
        scenario.controller_params.yaw_convention,
        limits=scenario.actuation == "rotors",
        allocation=scenario.allocation,  # wiring: the allocation rule
    )
    envelope = Envelope(scenario.limits)  # wiring: the flight envelope
    references = scenario.references()
    disturbances = scenario.disturbances()
    metrics = RunMetrics(scenario)
    info = run_info(scenario, controller.diagnostic_names, vehicle.as_dict(), params)
    started: list[Recorder] = []
    status, message, exit_code = "ok", "", 0
    steps = 0
    try:
        for rec in recorders:
            rec.start(info)
            started.append(rec)
        hover = vehicle.hover_speed_rad_s
        state = plant.reset(scenario.initial_state(), (hover, hover, hover, hover))
        dt = scenario.timestep_s
        sub = scenario.control_substeps
        log_sub = scenario.log_substeps
        n_steps = scenario.n_steps
        diagnostics = controller.diagnostics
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
        # the per-step path: bound methods looked up once (benchmarks/bench_step.py, issue 7)
        plant_step = plant.step
        add_metrics = metrics.add
        check = check_state
        dist = NO_DISTURBANCE
        disturbed = not disturbances.empty
        # wiring: the realised u goes back to the controller when the mixer gave something up
        # (a run that never saturates never calls it); the envelope is checked every control step
        realised = controller.realised
        outside = envelope.check
        for chunk0 in range(0, n_steps, CHUNK_STEPS):
            if should_stop is not None and should_stop():
                raise RunStopped
            for n in range(chunk0, min(chunk0 + CHUNK_STEPS, n_steps)):
                t = n * dt
                # one disturbance value per step: the one the plant gets is the one logged
                # (noise draws one value per step, logging on or off)
                if disturbed:
                    dist = disturbances(t)
                if n % sub == 0:
                    ref = references(t)
                    u = controller(t, state, ref)
                    mix = mixer(u)
                    omega_sq = mix.omega_sq
                    sat = mix.saturated  # mix.any_saturated, without the property call
                    if sat[0] or sat[1] or sat[2] or sat[3]:  # wiring: anti-windup
                        realised(mix.realised_u)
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
                        if record_one is not None:
                            record_one(sample)
                        else:
                            for rec_fn in record:
                                rec_fn(sample)
                    control_count += 1
                    reason = outside(t, state, ref)  # wiring: the flight envelope
                    if reason is not None:
                        raise VehicleLost(reason)
                state = plant_step(omega_sq, dist)
                steps = n + 1
                check(state)
            if progress is not None:
                progress(steps)
    except HealthError as exc:
        status, message, exit_code = "failed", str(exc), 3
    except VehicleLost as exc:  # wiring: status `lost`, exit 3, the log closed up to here
        status, message, exit_code = "lost", str(exc), 3
    except RunStopped:
        status, exit_code = "interrupted", getattr(should_stop, "exit_code", 130)  # cli/signals
        message = getattr(should_stop, "reason", "") or "stopped by a signal"
    except BaseException as exc:  # Ctrl-C, SIGTERM's exception (cli/signals.py) or a bug:
        interrupted = not isinstance(exc, Exception)  # the log's summary says it did not finish
        status = "interrupted" if interrupted else "failed"
        exit_code = getattr(exc, "exit_code", 130 if isinstance(exc, KeyboardInterrupt) else 1)
        message = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise
    finally:
        wall = time.perf_counter() - wall0
        summary = RunSummary(status, steps, wall, metrics.result(), message, exit_code)
        for rec in started:
            rec.close(summary)
    return RunResult(
        scenario=scenario.name,
        plant=scenario.plant,
        actuation=scenario.actuation,
        controller=scenario.controller,
        status=status,
        steps=steps,
        wall_s=wall,
        metrics=summary.metrics,
        message=message,
        exit_code=exit_code,
    )
