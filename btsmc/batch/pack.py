"""A block of cases packed into the float64 arrays the compiled loop reads (btsmc/batch/laws.py
names the columns), and the metrics read back from them.

Every constant is taken from the same objects the per-case loop builds (the scenario's
references and disturbances, the controllers' parameter classes, btsmc/dynamics.py's
coefficients, the vehicle), with the same expressions, so that the numbers match.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from btsmc import CHANNELS
from btsmc.batch import control, laws
from btsmc.controllers import make_controller
from btsmc.controllers.btsmc_law import SWITCHING_FUNCTIONS
from btsmc.controllers.params import ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.envelope import Envelope
from btsmc.metrics import SETTLING_BAND, RunMetrics, step_references
from btsmc.mixer import Mixer
from btsmc.plants.eq12 import body_constants, rotor_constants
from btsmc.scenario import Scenario
from btsmc.signals import Constant, Ramp, Sine, Step
from btsmc.vehicle import Vehicle, motor_lag_factor

CONTROLLER_CODES = {"pid": 0, "smc": 1, "btsmc": 2}
"""the controllers the batch has compiled laws for (btsmc/batch/analytic.py CTRL_*)"""

_PUSH_KINDS = {
    "step": laws.PUSH_STEP,
    "pulse": laws.PUSH_PULSE,
    "sine": laws.PUSH_SINE,
    "noise": laws.PUSH_NOISE,
}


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
    and log periods, and (BTSMC) the network size, which sets the arrays' shapes."""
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

    @property
    def size(self) -> int:
        return len(self.cases)


def _reference_row(signal: Any) -> list[float]:
    if isinstance(signal, Step):
        return [laws.REF_STEP, signal.value, signal.start, signal.initial, 0.0]
    if isinstance(signal, Sine):
        return [laws.REF_SINE, signal.amplitude, signal.omega, signal.phase, signal.offset]
    if isinstance(signal, Ramp):
        return [laws.REF_RAMP, signal.slope, signal.start, signal.offset, 0.0]
    if isinstance(signal, Constant):
        return [laws.REF_CONSTANT, signal.value, 0.0, 0.0, 0.0]
    raise TypeError(f"the batch has no compiled reference for {type(signal).__name__}")


def _mixer_row(mixer: Mixer) -> list[float]:
    """btsmc/mixer.py Mixer's constants, read from the loop's own mixer (control.py MX_*)."""
    return [
        mixer._a,
        mixer._b,
        mixer._c,
        *mixer._signs,
        mixer.omega_sq_max,
        1.0 if mixer.limits else 0.0,
        mixer._kp,
        mixer._cd,
        1.0 if mixer.allocation == "priority" else 0.0,
        float(mixer._sigma),
    ]


def _envelope_row(envelope: Envelope) -> list[float]:
    """btsmc/envelope.py Envelope's bounds (inf, or -inf for the tilt, where switched off)."""
    e = envelope
    return [e._cos_tilt, e._attitude, e._z, e._speed, e._rate]


def _model_row(m: ModelCoefficients) -> list[float]:
    f = [m.f1, m.f2, m.f3, m.f4, m.f5, m.f6, m.f7, m.f8, m.f9]
    return [*f, m.b1, m.b2, m.b3, m.gravity, m.mass]


def _gains_row(name: str, params: Any) -> list[float]:
    row = [0.0] * laws.GAIN_COLS
    if name == "pid":
        row[0:12] = [*params.kp.as_tuple(), *params.ki.as_tuple(), *params.kd.as_tuple()]
    elif name == "smc":
        row[0:4] = params.c.as_tuple()
        row[4:8] = params.k.as_tuple()
        row[8:12] = [1.0 / x for x in params.boundary_layer.as_tuple()]
        row[12] = float(SWITCHING_FUNCTIONS.index(params.switching))
        row[13] = 1.0 if params.nominal_model else 0.0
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
    pushes_of = [c.scenario.disturbances().pushes for c in cases]
    npush = max((len(p) for p in pushes_of), default=0)
    pushes = np.zeros((n, npush, laws.PUSH_COLS))
    pushes[:, :, laws.P_KIND] = laws.PUSH_NONE
    noise_counts = np.zeros(n, dtype=np.int64)
    refs = np.zeros((n, 4, laws.REF_COLS))
    plan = np.zeros((n, 4, laws.STEP_COLS))
    acc = np.zeros((n, laws.METRIC_COLS))
    acc[:, laws.M_LAST_OUT : laws.M_LAST_OUT + 4] = math.nan  # None: never outside yet
    body, rotor, mix, model, gains, bt_p, bt_m, env = [], [], [], [], [], [], [], []
    lag = np.ones(n)
    initial = np.zeros((n, 8))
    hover = np.zeros(n)
    for ci, case in enumerate(cases):
        sc = case.scenario
        for j, p in enumerate(pushes_of[ci]):
            k = -1.0
            if p.kind == "noise":
                k = float(noise_counts[ci])
                noise_counts[ci] += 1
            pushes[ci, j] = [
                CHANNELS.index(p.channel),
                _PUSH_KINDS[p.kind],
                p.start,
                p.end,
                p.magnitude,
                p.amplitude,
                p.omega,
                p.phase,
                p.std,
                k,
            ]
        for i, sig in enumerate(sc.references().signals):
            refs[ci, i] = _reference_row(sig)
        for i, (initial_v, final, start) in step_references(sc).items():
            size = abs(final - initial_v)
            direction = 1.0 if final >= initial_v else -1.0
            plan[ci, i] = [1.0, final, direction, SETTLING_BAND * size, start]
        params = flown_params(sc)
        coeffs = ModelCoefficients.from_vehicle(case.controller_vehicle, params.yaw_convention)
        body.append(body_constants(case.vehicle))
        rotor.append(rotor_constants(case.vehicle))
        rotors = sc.actuation == "rotors"
        mixer = Mixer(case.vehicle, params.yaw_convention, limits=rotors, allocation=sc.allocation)  # type: ignore[arg-type]
        mix.append(_mixer_row(mixer))
        env.append(_envelope_row(Envelope(sc.limits)))
        if rotors:  # both plants: the lag under `rotors` only (AnalyticPlant, MujocoPlant)
            lag[ci] = motor_lag_factor(case.vehicle.motor_time_constant_s, sc.timestep_s)
        model.append(_model_row(coeffs))
        gains.append(_gains_row(name, params))
        if name == "btsmc":
            ctl = make_controller(name, params, case.controller_vehicle, sc.control_period_s)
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
    )


def metrics_of(scenario: Scenario, acc: np.ndarray) -> dict[str, dict[str, Any]]:
    """RunMetrics.result() of a case from its accumulator row: a RunMetrics given the row's
    sums, so that the final arithmetic (rmse, the held last input, settling) is the one code."""
    m = RunMetrics(scenario)
    count = int(acc[laws.M_COUNT])
    m.count = count
    m._sum_sq = [float(v) for v in acc[laws.M_SUM_SQ : laws.M_SUM_SQ + 4]]
    m._max = [float(v) for v in acc[laws.M_MAX : laws.M_MAX + 4]]
    m._last = [float(v) for v in acc[laws.M_LAST : laws.M_LAST + 4]]
    m._effort = [float(v) for v in acc[laws.M_EFFORT : laws.M_EFFORT + 4]]
    m._variation = [float(v) for v in acc[laws.M_VAR : laws.M_VAR + 4]]
    if count:
        m._u_prev = tuple(float(v) for v in acc[laws.M_U_PREV : laws.M_U_PREV + 4])  # type: ignore[assignment]
    m._t_first = float(acc[laws.M_T_FIRST])
    m._t_prev = float(acc[laws.M_T_PREV])
    m._saturated = int(acc[laws.M_SATURATED])
    for i in m._excess:
        m._excess[i] = float(acc[laws.M_EXCESS + i])
        last = float(acc[laws.M_LAST_OUT + i])
        m._last_outside[i] = None if math.isnan(last) else last
        m._outside_now[i] = bool(acc[laws.M_OUT_NOW + i] != 0.0)
    return m.result()
