"""The analytic plant over a batch: Eq. 12 with RK4 (or the block's `integrator:`,
timing.integrator), the whole closed loop of a case compiled
into one function (`advance`), no Python per step.

`advance` runs physics steps [n0, n1) of one case, without the GIL (btsmc/batch/blocks.py runs
the cases on a thread pool), through the order of btsmc/loop.py `run`: per step n at t = n dt,
the disturbance (btsmc/batch/step.py), the control step every control period
(btsmc/batch/control.py `controlled`) and the rotor lag; then one
RK4 step with the command held, and the health check. A case that fails the check or leaves
the envelope stops there with its status set (the caller re-runs it per case for the exact
message). The RK4 step is btsmc/plants/eq12.py's `eq12_step` of `eq12_rates`, the very source
AnalyticPlant runs, with its default options (the paper's gyroscopic sign and friction, Euler
rates as body rates), without the x and y rows unless something reads them: a position loop
(references.position), the sensors' accelerometer or the wind's drag on the airspeed. Otherwise
they feed no other row and nothing the batch reports reads them, so x, y and their rates stay 0
(eq12_rates' `horizontal`). With wind, btsmc/wind/field.py's `wind_at` and `wind_advance` run
once per physics step, as the per-case loop calls them.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.np.unsafe.ndarray import to_fixed_tuple

from btsmc.batch.control import (
    CTRL_BTSMC,
    CTRL_PID,
    CTRL_SMC,
    ControlLaw,
    ControlRecord,
    controlled,
)
from btsmc.batch.inputs import (
    STATUS_FAILED,
    STATUS_LOST,
    STATUS_RUNNING,
    AnalyticCases,
    Outcome,
    Rotors,
    Timing,
    WindCases,
)
from btsmc.batch.laws import healthy
from btsmc.batch.sensing import SensingCases, seen_channels
from btsmc.batch.step import acting, disturbed, pushed
from btsmc.plants.eq12 import BODY_CONSTANTS, ROTOR_CONSTANTS, eq12_rates, eq12_step
from btsmc.rotations import body_from_euler_rates, quat_from_euler
from btsmc.sensing.step import sense_step
from btsmc.wind.field import WIND_DRAWS, wind_advance, wind_at

GYRO_PAPER = 1.0
"""Xi-bar's sign: the paper's (Eq. 9), AnalyticPlant's default"""

__all__ = [
    "CTRL_BTSMC",
    "CTRL_PID",
    "CTRL_SMC",
    "STATUS_FAILED",
    "STATUS_LOST",
    "STATUS_RUNNING",
    "advance",
]


@njit(cache=True, nogil=True)
def advance(
    c: int,
    n0: int,
    n1: int,
    timing: Timing,
    plant: AnalyticCases,
    rotors: Rotors,
    law: ControlLaw,
    record: ControlRecord,
    pushes: np.ndarray,
    draws: np.ndarray,
    wind: WindCases,
    wind_draws: np.ndarray,
    outcome: Outcome,
    sensing: SensingCases,
) -> None:
    """Physics steps [n0, n1) of case c, if it is still running (see the module docstring).

    c: the case (its row in every array below).
    n0, n1: the first and the end step of this stretch.
    timing: the block's clock (inputs.Timing).
    plant: the cases' constants and 12-states (inputs.AnalyticCases), states in place.
    rotors: their lag, acting and commanded w_i^2 (inputs.Rotors), in place.
    law: the controller, its constants and memory rows (control.ControlLaw), memory in place.
    record: the metrics' accumulators and the kept samples (control.ControlRecord), in place.
    pushes: (cases, pushes, PUSH_COLS) the disturbances (btsmc/signals.py push rows).
    draws: (cases, n1 - n0, noise pushes) float64 this stretch's standard normal draws, row
        n - n0 for step n; (cases, 1, ...) of zeros, never read, when no case has noise.
    wind: the cases' wind (inputs.WindCases), the filters in place.
    wind_draws: (cases, n1 - n0, WIND_DRAWS) this stretch's draws of the turbulence, as `draws`;
        (cases, 1, WIND_DRAWS) of zeros, never read, when no case is turbulent.
    outcome: status and steps done per case (inputs.Outcome), in place.
    sensing: the block's sensors and estimators (btsmc/batch/sensing.py), in place; with
        sensors, the x and y rows are integrated too (the accelerometer senses them) and the
        controller gets the estimate.
    """
    status, steps = outcome.status, outcome.steps
    if status[c] != STATUS_RUNNING:
        return
    dt = timing.dt
    noisy = draws.shape[1] > 1
    state, spd = plant.state[c], plant.speeds[c]
    body = to_fixed_tuple(plant.body[c], BODY_CONSTANTS)
    rotor = to_fixed_tuple(plant.rotor[c], ROTOR_CONSTANTS)
    x = to_fixed_tuple(state, 12)
    sp = (spd[0], spd[1], spd[2], spd[3])
    push = pushes[c]
    on = disturbed(push)
    k, act, cmd = rotors.lag[c], rotors.acting[c], rotors.command[c]
    horizontal = law.outer[c] != 0.0  # x and y integrated only where a position loop reads them
    sensed = sensing.on
    horizontal = horizontal or sensed  # (the accelerometer senses x and y too)
    row = 0
    vb = sensing.v_before[c] if sensed else sensing.v_before[0]
    v_before = (vb[0], vb[1], vb[2])
    windy = wind.windy[c] != 0
    horizontal = horizontal or windy  # (the drag acts on the airspeed)
    turbulent = wind_draws.shape[1] > 1
    wrow, gusts, wf = wind.rows[c], wind.gusts[c], wind.filters[c]
    filters = (wf[0], wf[1], wf[2], wf[3], wf[4])
    air = (0.0, 0.0, 0.0)
    for n in range(n0, n1):
        t = n * dt
        dist = (0.0, 0.0, 0.0, 0.0)
        if on:
            dist = pushed(on, push, draws[c, n - n0 if noisy else 0], t)
        if windy:
            air = wind_at(wrow, gusts, filters, t)
            filters = wind_advance(wrow, filters, wind_draws[c, n - n0 if turbulent else 0])
        pqr = (0.0, 0.0, 0.0)
        if sensed:  # the sensors and estimator, every physics step (btsmc/loop.py)
            velocity = (x[3], x[4], x[5])
            pqr = body_from_euler_rates(x[6], x[7], x[9], x[10], x[11])
            row = sense_step(
                n, sensing.plan[c], quat_from_euler(x[6], x[7], x[8]), pqr, velocity, v_before,
                (x[0], x[1], x[2]), x[8], sensing.draws[c, n - n0], sensing.bias[c],
                sensing.held[c], sensing.ring[c], sensing.filt[c],
            )  # fmt: skip
            v_before = velocity
        if n % timing.sub == 0:
            xs = (x[6], x[7], x[8], x[2])
            dxs = (x[9], x[10], x[11], x[5])
            if not sensed:  # (with sensors: this step's, computed above)
                pqr = body_from_euler_rates(x[6], x[7], x[9], x[10], x[11])
            sx, sdx = seen_channels(sensing, c, row, xs, dxs)
            pos, vel = (x[0], x[1], x[2]), (x[3], x[4], x[5])
            if not controlled(
                law.ctype, c, t, xs, dxs, sx, sdx, sp, pqr, cmd, law, record, pos, vel
            )[1]:
                status[c] = STATUS_LOST
                break
        w = acting(k, act, cmd)
        torque = (dist[0], dist[1], dist[2])
        x, sp = eq12_step(
            eq12_rates, x, dt, w, torque, dist[3], air, body, rotor, GYRO_PAPER, horizontal,
            timing.integrator,
        )  # fmt: skip
        steps[c] = n + 1
        if not healthy(x[6], x[7], x[8], x[9], x[10], x[11], x[2], x[5]):
            status[c] = STATUS_FAILED
            break
    if sensed:
        vb[0], vb[1], vb[2] = v_before
    for j in range(12):
        state[j] = x[j]
    spd[0], spd[1], spd[2], spd[3] = sp
    for j in range(WIND_DRAWS):
        wf[j] = filters[j]
