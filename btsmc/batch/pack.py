"""A block of cases packed into the float64 arrays the compiled loop reads (the domain modules
name the columns: btsmc/batch/laws.py lists them), and the metrics read back from them.

Every constant is taken from the same objects the per-case loop builds (the scenario's
references and disturbances, the controllers' parameter classes, btsmc/dynamics.py's
coefficients, the vehicle), with the same expressions, so that the numbers match.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from btsmc.batch import control, laws
from btsmc.batch.sensing import sensing_key
from btsmc.controllers import make_controller
from btsmc.controllers.base import model_row
from btsmc.controllers.params import ControllerParams
from btsmc.controllers.pid import pid_gains
from btsmc.controllers.smc import smc_gains
from btsmc.dynamics import ModelCoefficients
from btsmc.envelope import Envelope
from btsmc.metrics import RunMetrics, new_accumulator, step_plan
from btsmc.mixer import Mixer
from btsmc.plants.eq12 import INTEGRATOR_RK4, body_constants, rotor_constants
from btsmc.plants.integrators import analytic_code
from btsmc.position.law import GAIN_COLS, MEMORY_COLS, VEHICLE_COLS
from btsmc.position.metrics import new_position_accumulator, position_result
from btsmc.position.outer import position_loop, vehicle_row
from btsmc.scenario import Scenario
from btsmc.signals import P_KIND, PUSH_NOISE, PUSH_NONE
from btsmc.trajectories.paths import PATH_COLS, POLY_COEFFS
from btsmc.vehicle import Vehicle, motor_lag_factor
from btsmc.wind.field import GUST_COLS, WIND_COLS, WindField

CONTROLLER_CODES = {"pid": 0, "smc": 1, "btsmc": 2}
"""the controllers the batch has compiled laws for (btsmc/batch/analytic.py CTRL_*)"""


@dataclass(frozen=True)
class Case:
    """One run of a batch: its scenario, the vehicle it flies and the one its controller's
    nominal model is built from, and (MuJoCo) the compiled model it flies."""

    scenario: Scenario
    vehicle: Vehicle
    controller_vehicle: Vehicle
    model: Any = None


def flown_params(scenario: Scenario) -> ControllerParams:
    """The controller's parameters as flown: the tuning resolved for the actuation, as
    btsmc/loop.py's `build` resolves it (data only: the same laws, other constants)."""
    return scenario.controller_params.for_actuation(scenario.actuation)


def group_key(scenario: Scenario) -> tuple[Any, ...]:
    """Cases with the same key step together: plant, controller, time step, duration, control
    and log periods, (BTSMC) the network size, which sets the arrays' shapes, and the
    integrator (`integrator:`, one per block)."""
    nodes = getattr(flown_params(scenario), "rbf_nodes", 0)
    return (
        scenario.plant,
        scenario.controller,
        scenario.timestep_s,
        scenario.n_steps,
        scenario.control_substeps,
        scenario.control_period_s,
        scenario.log_substeps,
        nodes,
        sensing_key(scenario),
        scenario.spec.integrator,
    )


@dataclass
class Packed:
    """The arrays of one block of cases (one row per case), as btsmc/batch/analytic.py's
    `advance` takes them."""

    cases: list[Case]
    ctype: int
    dt: float
    control_dt: float
    sub: int
    log_sub: int
    n_steps: int
    body: np.ndarray
    """(cases, BODY_CONSTANTS) the analytic plant's body constants (btsmc/plants/eq12.py)"""
    rotor: np.ndarray
    """(cases, ROTOR_CONSTANTS) the analytic plant's rotor constants (btsmc/plants/eq12.py)"""
    mix: np.ndarray
    """(cases, control.MIX_COLS) the mixer's constants (btsmc/batch/control.py MX_*)"""
    lag: np.ndarray
    """(cases,) the rotors' lag factor per physics step (1.0: none)"""
    env: np.ndarray
    """(cases, control.ENV_COLS) the flight envelope's bounds"""
    model: np.ndarray
    gains: np.ndarray
    bt_params: np.ndarray
    bt_memory: np.ndarray
    integral: np.ndarray
    refs: np.ndarray
    pushes: np.ndarray
    noise_counts: np.ndarray
    plan: np.ndarray
    acc: np.ndarray
    initial: np.ndarray
    """(cases, 8): phi, theta, psi, their rates, z, z_rate at the start"""
    hover: np.ndarray
    """(cases,) the rotor speed that holds each vehicle's weight [rad/s]"""
    outer: Outer
    """the position loops (references.position; rows of zeros where there is none)"""
    winds: list[WindField | None]
    """each case's wind (Scenario.wind), None without a `wind:` block"""
    wind_rows: np.ndarray
    """(cases, WIND_COLS) the winds' rows (btsmc/wind/field.py), zeros without wind"""
    wind_gusts: np.ndarray
    """(cases, gusts, GUST_COLS) their gusts, padded with rows of duration 0"""
    integrator: int = INTEGRATOR_RK4
    """the analytic plant's scheme, one per block (group_key): btsmc/plants/eq12.py INTEGRATOR_*"""

    @property
    def size(self) -> int:
        return len(self.cases)


@dataclass
class Outer:
    """The position loops of a block, one row per case (ControlLaw's outer .. pos_dt and
    ControlRecord's pos_acc, btsmc/batch/control.py), from the case's own PositionLoop."""

    on: np.ndarray
    paths: np.ndarray
    coeffs: np.ndarray
    gains: np.ndarray
    vehicle: np.ndarray
    memory: np.ndarray
    held: np.ndarray
    sub: np.ndarray
    dt: np.ndarray
    acc: np.ndarray


def pack_outer(cases: Sequence[Case]) -> Outer:
    """The position loops of `cases`, built as btsmc/loop.py's `build` builds them."""
    n = len(cases)
    loops = [position_loop(c.scenario, c.controller_vehicle) for c in cases]
    segments = max((lp.path.coeffs.shape[0] for lp in loops if lp is not None), default=1)
    out = Outer(
        on=np.zeros(n),
        paths=np.zeros((n, PATH_COLS)),
        coeffs=np.zeros((n, segments, 3, POLY_COEFFS)),
        gains=np.zeros((n, GAIN_COLS)),
        vehicle=np.zeros((n, VEHICLE_COLS)),
        memory=np.zeros((n, MEMORY_COLS)),
        held=np.zeros((n, 6)),
        sub=np.ones(n, dtype=np.int64),
        dt=np.zeros(n),
        acc=np.array([new_position_accumulator() for _ in range(n)]).reshape(n, -1),
    )
    for ci, lp in enumerate(loops):
        if lp is None:
            continue
        out.on[ci] = 1.0
        out.paths[ci] = lp.path.row
        out.coeffs[ci, : lp.path.coeffs.shape[0]] = lp.path.coeffs
        out.gains[ci] = lp.spec.params.row()
        out.vehicle[ci] = vehicle_row(cases[ci].controller_vehicle)
        out.sub[ci] = lp.substeps
        out.dt[ci] = lp.period_s
    return out


def _reference_row(signal: Any) -> list[float]:
    row = signal.row()
    if row is None:
        raise TypeError(f"the batch has no compiled reference for {type(signal).__name__}")
    return row


def _gains_row(name: str, params: Any) -> list[float]:
    row = [0.0] * laws.GAIN_COLS
    if name == "pid":
        row[0:12] = pid_gains(params)
    elif name == "smc":
        row[:] = smc_gains(params)
    return row


def pack(cases: Sequence[Case]) -> Packed:
    """The arrays of `cases`, which must share one group_key."""
    first = cases[0].scenario
    keys = {group_key(c.scenario) for c in cases}
    if len(keys) != 1:
        raise ValueError(f"a block must share plant, controller and timing, not {sorted(keys)}")
    name = first.controller
    if name not in CONTROLLER_CODES:
        raise ValueError(f"the batch has no compiled law for controller {name!r}")
    n = len(cases)
    rows_of = [c.scenario.disturbances().rows for c in cases]
    npush = max((len(r) for r in rows_of), default=0)
    pushes = np.zeros((n, npush, laws.PUSH_COLS))
    pushes[:, :, P_KIND] = PUSH_NONE
    noise_counts = np.zeros(n, dtype=np.int64)
    refs = np.zeros((n, 4, laws.REF_COLS))
    plan = np.zeros((n, 4, laws.STEP_COLS))
    plan[:, :, 0] = -1.0  # no step channel
    acc = np.zeros((n, laws.METRIC_COLS))
    body, rotor, mix, model, gains, bt_p, bt_m, env = [], [], [], [], [], [], [], []
    lag = np.ones(n)
    initial = np.zeros((n, 8))
    hover = np.zeros(n)
    winds = [c.scenario.wind() for c in cases]
    wind_rows = np.zeros((n, WIND_COLS))
    wind_gusts = np.zeros((n, max((len(w.gusts) for w in winds if w), default=0), GUST_COLS))
    for ci, wind in enumerate(winds):
        if wind is not None:
            wind_rows[ci] = wind.row
            if wind.gusts:
                wind_gusts[ci, : len(wind.gusts)] = wind.gusts
    for ci, case in enumerate(cases):
        sc = case.scenario
        rows = rows_of[ci]
        if rows:
            pushes[ci, : len(rows)] = rows
        noise_counts[ci] = sum(1 for row in rows if row[P_KIND] == PUSH_NOISE)
        for i, sig in enumerate(sc.references().signals):
            refs[ci, i] = _reference_row(sig)
        for j, row in enumerate(step_plan(sc)):
            plan[ci, j] = row
        acc[ci] = new_accumulator()
        params = flown_params(sc)
        coeffs = ModelCoefficients.from_vehicle(case.controller_vehicle, params.yaw_convention)
        body.append(body_constants(case.vehicle))
        rotor.append(rotor_constants(case.vehicle))
        rotors = sc.actuation == "rotors"
        mixer = Mixer(case.vehicle, params.yaw_convention, limits=rotors, allocation=sc.allocation)  # type: ignore[arg-type]
        mix.append(mixer.constants())
        env.append(Envelope(sc.limits).constants())
        if rotors:  # both plants: the lag under `rotors` only (AnalyticPlant, MujocoPlant)
            lag[ci] = motor_lag_factor(case.vehicle.motor_time_constant_s, sc.timestep_s)
        model.append(model_row(coeffs))
        gains.append(_gains_row(name, params))
        if name == "btsmc":
            ctl = make_controller(name, params, case.controller_vehicle, sc.control_period_s)
            ctl.reset()  # the state a run starts from, as the loop resets it
            bt_p.append(ctl.params_array)  # type: ignore[attr-defined]
            bt_m.append(np.array(ctl.memory))  # type: ignore[attr-defined]
        i0 = sc.initial_state()
        rates = [i0.phi_rate, i0.theta_rate, i0.psi_rate]
        initial[ci] = [i0.phi, i0.theta, i0.psi, *rates, i0.z, i0.z_rate]
        hover[ci] = case.vehicle.hover_speed_rad_s
    return Packed(
        cases=list(cases),
        ctype=CONTROLLER_CODES[name],
        dt=first.timestep_s,
        control_dt=first.control_period_s,
        sub=first.control_substeps,
        log_sub=first.log_substeps,
        n_steps=first.n_steps,
        body=np.array(body),
        rotor=np.array(rotor),
        mix=np.array(mix),
        lag=lag,
        env=np.array(env),
        model=np.array(model),
        gains=np.array(gains),
        bt_params=np.array(bt_p) if bt_p else np.zeros((n, 4, 1)),
        bt_memory=np.array(bt_m) if bt_m else np.zeros((n, 1)),
        integral=np.zeros((n, control.PID_COLS)),
        refs=refs,
        pushes=pushes,
        noise_counts=noise_counts,
        plan=plan,
        acc=acc,
        initial=initial,
        hover=hover,
        outer=pack_outer(cases),
        winds=winds,
        wind_rows=wind_rows,
        wind_gusts=wind_gusts,
        integrator=analytic_code(first.spec.integrator) if first.plant == "analytic" else 0,
    )


def metrics_of(
    scenario: Scenario,
    acc: np.ndarray,
    pos_acc: np.ndarray | None = None,
    sensing: Any = None,
    j: int = 0,
) -> dict[str, dict[str, Any]]:
    """RunMetrics.result() of a case from its accumulator row (RunMetrics.from_accumulator), so
    that the final arithmetic (rmse, the held last input, settling) is the one code; with a
    position path, the position metrics from its `pos_acc` row too (btsmc/position/metrics.py);
    with sensors, the estimation metrics of case j of the block's `sensing`
    (btsmc/batch/sensing.py) after them, as btsmc/loop.py adds them."""
    out = RunMetrics.from_accumulator(scenario, acc).result()
    if pos_acc is not None and scenario.position_path is not None:
        out.update(position_result([float(v) for v in pos_acc]))
    if sensing is not None:
        out.update(sensing.metrics(j))
    return out
