"""The named inputs of the batch's compiled kernels (btsmc/batch/analytic.py `advance`,
btsmc/batch/mujoco_laws.py `between`): NamedTuples of arrays and numbers, which numba takes as
they are. Arrays are float64 unless said otherwise, one row per case ("cases" below); the kernels
write the ones marked "in place".
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

STATUS_RUNNING, STATUS_FAILED, STATUS_LOST = 0, 1, 2
"""a case's status: running (or ran to the end), failed the health check, left the envelope"""


class Timing(NamedTuple):
    """The block's clock: dt, the physics step [s]; sub, physics steps per control step;
    integrator, the analytic plant's time-stepping scheme (btsmc/plants/eq12.py INTEGRATOR_*;
    MuJoCo's is its models' opt.integrator). What the control step takes (the controller, its
    rows, the metrics and the kept samples) is btsmc/batch/control.py's ControlLaw and
    ControlRecord."""

    dt: float
    sub: int
    integrator: int


class Rotors(NamedTuple):
    """The rotors of every case (btsmc/plants/rotors.py).

    lag: (cases,) the lag factor k per physics step [1] (1.0: none); acting: (cases, 4) the
    w_i^2 acting [rad^2/s^2], in place; command: (cases, 4) the mixer's last w_i^2
    [rad^2/s^2], in place.
    """

    lag: np.ndarray
    acting: np.ndarray
    command: np.ndarray


class Outcome(NamedTuple):
    """How far each case got, in place.

    status: (cases,) int64 STATUS_*; steps: (cases,) int64 physics steps done.
    """

    status: np.ndarray
    steps: np.ndarray


class AnalyticCases(NamedTuple):
    """The analytic plant of every case (btsmc/plants/eq12.py).

    body: (cases, BODY_CONSTANTS) eq12.body_constants; rotor: (cases, ROTOR_CONSTANTS)
    eq12.rotor_constants; state: (cases, 12) the 12-state (x, y and their rates stay 0: nothing
    the batch reports reads them), in place; speeds: (cases, 4) the rotor speeds [rad/s], in
    place.
    """

    body: np.ndarray
    rotor: np.ndarray
    state: np.ndarray
    speeds: np.ndarray


class MujocoCases(NamedTuple):
    """The cases' rows of `mujoco.batch.Batch` and what the loop around it reads.

    layout: (LAYOUT_COLS,) the model's qpos0, dof0 (the free joint's first qpos and DOF), the
    spin DOFs (4) and spin directions (4, +-1); drag: (cases, 6) K_fd [N s/m] then K_fa
    [N m/(rad/s)^2]; qpos, qvel, ctrl, qfrc: the batch's qpos, qvel, ctrl and qfrc_applied
    rows (ctrl and qfrc in place); warning: (cases, mjNWARNING, 2) int32 the batch's warning
    counters; read: (cases, READ_COLS) the state read after each step (mujoco_laws.R_*), in
    place.
    """

    layout: np.ndarray
    drag: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    qfrc: np.ndarray
    warning: np.ndarray
    read: np.ndarray


class WindCases(NamedTuple):
    """The wind of every case (btsmc/wind/field.py).

    windy: (cases,) int64 1 where the case has a `wind:` block (its x, y and their rates are
    then carried: the drag's airspeed), else 0 (its wind stays (0, 0, 0)); rows: (cases,
    WIND_COLS) field.wind_row; gusts: (cases, gusts, GUST_COLS) field.gust_rows, padded with
    rows of duration 0 (never active); filters: (cases, WIND_DRAWS) the turbulence filters'
    state, in place.
    """

    windy: np.ndarray
    rows: np.ndarray
    gusts: np.ndarray
    filters: np.ndarray
