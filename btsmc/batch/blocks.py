"""Running one packed block of cases: the analytic plant in compiled stretches of steps, the
MuJoCo plant on `mujoco.batch.Batch` with the compiled controllers between its steps.

Noise: each case draws from its own generator seeded with its scenario's seed, in blocks of
DisturbanceSet's size (one row per physics step, whether the push is active or not), exactly as
btsmc/signals.py does per case; the analytic plant runs one block's steps per compiled call.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numba
import numpy as np

from btsmc.batch.analytic import advance
from btsmc.batch.control import ControlLaw, ControlRecord
from btsmc.batch.inputs import (
    STATUS_FAILED,
    STATUS_RUNNING,
    AnalyticCases,
    MujocoCases,
    Outcome,
    Rotors,
    Timing,
    WindCases,
)
from btsmc.batch.pack import Packed
from btsmc.batch.sensing import BlockSensing
from btsmc.plants.integrators import set_mujoco_integrator
from btsmc.rotations import body_from_euler_rates, quat_from_euler
from btsmc.sensing.pipeline import BLOCK_ROWS as SENSOR_BLOCK_ROWS
from btsmc.signals import DisturbanceSet
from btsmc.wind.field import WIND_DRAWS

BLOCK_STEPS = DisturbanceSet._BLOCK
"""physics steps per compiled stretch: one block of noise draws"""
if BLOCK_STEPS != SENSOR_BLOCK_ROWS:  # a stretch reads one block of sensor draws too
    raise ImportError("the disturbance and sensor draws must come in blocks of one size")

KEEP_FIELDS = ("t", "x", "ref", "u")


@dataclass
class BlockRun:
    """What a block's run leaves: per case status (0 ran to the end, 1 failed, 2 left the flight
    envelope: inputs.STATUS_*), steps done, the
    metrics' accumulator rows and the kept samples (empty unless asked for)."""

    status: np.ndarray
    steps: np.ndarray
    acc: np.ndarray
    kept: dict[str, np.ndarray]
    stopped: bool = False
    pos_acc: np.ndarray | None = None
    """the position metrics' accumulator rows (btsmc/position/metrics.py)"""
    sensing: BlockSensing | None = None
    """the block's sensors and estimators (their estimation metrics), None without"""


class _Noise:
    """The cases' standard normal draws, block by block, from per-case seeded generators."""

    def __init__(self, packed: Packed) -> None:
        self.counts = packed.noise_counts
        self.width = max(1, int(self.counts.max(initial=0)))
        self.rngs = [
            np.random.default_rng(c.scenario.seed) if k else None
            for c, k in zip(packed.cases, self.counts, strict=True)
        ]
        rows = BLOCK_STEPS if self.counts.any() else 1  # no noise: never read
        self.block = np.zeros((packed.size, rows, self.width))

    def next_block(self) -> np.ndarray:
        for i, rng in enumerate(self.rngs):
            if rng is not None:
                k = int(self.counts[i])
                self.block[i, :, :k] = rng.standard_normal((BLOCK_STEPS, k))
        return self.block


def _sensing(packed: Packed) -> BlockSensing:
    gravity = np.array([c.vehicle.gravity_m_s2 for c in packed.cases])
    return BlockSensing([c.scenario for c in packed.cases], gravity)


class _WindNoise:
    """The turbulent cases' draws, block by block, from each case's own WindField (the very
    object and generator the per-case loop would step), and the cases' WindCases."""

    def __init__(self, packed: Packed) -> None:
        winds = packed.winds
        for w in winds:
            if w is not None:
                w.reset()
        self.turbulent = [i for i, w in enumerate(winds) if w is not None and w.turbulent]
        rows = BLOCK_STEPS if self.turbulent else 1  # none turbulent: never read
        self.block = np.zeros((packed.size, rows, WIND_DRAWS))
        filters = np.zeros((packed.size, WIND_DRAWS))
        for i, w in enumerate(winds):
            if w is not None:
                filters[i] = w.filters
        windy = np.array([w is not None for w in winds], dtype=np.int64)
        self.cases = WindCases(windy, packed.wind_rows, packed.wind_gusts, filters)
        self.winds = winds
        turbulent = set(self.turbulent)
        self.drawn = [w if i in turbulent else None for i, w in enumerate(winds)]

    def fill(self, i: int, rows: int = BLOCK_STEPS) -> None:
        """Case i's draws of the next `rows` physics steps into block[i, :rows] (WindField.fill),
        nothing unless it is turbulent."""
        w = self.drawn[i]
        if w is not None:
            w.fill(self.block[i, :rows])

    def next_block(self, rows: int = BLOCK_STEPS) -> np.ndarray:
        for i in self.turbulent:
            self.fill(i, rows)
        return self.block


def next_draws(
    noise: _Noise,
    noisy: bool,
    sensing: BlockSensing,
    wind: _WindNoise,
    draws: np.ndarray,
    wind_draws: np.ndarray,
    rows: int = BLOCK_STEPS,
) -> tuple[np.ndarray, np.ndarray]:
    """The next block's draws of whatever draws: the disturbances' noise (when `noisy`), the
    sensors' and the turbulence's of the `rows` physics steps the run reads (in `sensing`,
    when on); returns the noise and the turbulence blocks, `draws` and `wind_draws` as they
    were where nothing draws."""
    if noisy:
        draws = noise.next_block()
    if sensing.on:
        sensing.next_block(rows)
    if wind.turbulent:
        wind_draws = wind.next_block(rows)
    return draws, wind_draws


def _timing(packed: Packed) -> Timing:
    return Timing(packed.dt, packed.sub, packed.integrator)


def _law(packed: Packed) -> ControlLaw:
    p, o = packed, packed.outer
    return ControlLaw(
        p.ctype, p.control_dt, p.refs, p.mix, p.env, p.model, p.gains, p.bt_params, p.bt_memory,
        p.integral, p.plan, o.on, o.paths, o.coeffs, o.gains, o.vehicle, o.memory, o.held, o.sub,
        o.dt,
    )  # fmt: skip


def _rotors(packed: Packed) -> Rotors:
    """The rotors at the start: acting at the hover speed squared (the plants' reset)."""
    h = packed.hover
    acting = np.repeat((h * h)[:, None], 4, axis=1)
    return Rotors(packed.lag, acting, np.zeros((packed.size, 4)))


def _outcome(packed: Packed) -> Outcome:
    return Outcome(np.zeros(packed.size, dtype=np.int64), np.zeros(packed.size, dtype=np.int64))


def _record(packed: Packed, keep: bool) -> ControlRecord:
    """The metrics' accumulators and, with `keep`, room for every log_sub-th control sample."""
    n = packed.size
    samples = 0
    if keep:
        samples = math.ceil(math.ceil(packed.n_steps / packed.sub) / packed.log_sub)
    return ControlRecord(
        bool(keep),
        packed.log_sub,
        packed.acc,
        np.zeros((n, samples)),
        np.zeros((n, samples, 4)),
        np.zeros((n, samples, 4)),
        np.zeros((n, samples, 4)),
        packed.outer.acc,
    )


def _kept(record: ControlRecord) -> dict[str, np.ndarray]:
    return dict(zip(KEEP_FIELDS, record[3:7], strict=True))


def run_analytic(
    packed: Packed,
    keep: bool = False,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[int], None] | None = None,
) -> BlockRun:
    """Fly every case of `packed` on the analytic plant (Eq. 12, RK4 or the cases'
    `integrator:`) to its end."""
    n = packed.size
    state = np.zeros((n, 12))
    ini = packed.initial
    state[:, 2], state[:, 5] = ini[:, 6], ini[:, 7]
    state[:, 6:12] = ini[:, 0:6]
    speeds = np.repeat(packed.hover[:, None], 4, axis=1)
    plant = AnalyticCases(packed.body, packed.rotor, state, speeds)
    timing, law, rotors = _timing(packed), _law(packed), _rotors(packed)
    outcome, record = _outcome(packed), _record(packed, keep)
    noise = _Noise(packed)
    noisy = bool(packed.noise_counts.any())
    sensing = _sensing(packed)
    wind = _WindNoise(packed)
    sensed, turbulent = sensing.on, bool(wind.turbulent)
    stopped = False
    # each case's compiled stretch runs without the GIL; the cases are handed out one by one,
    # so that no thread waits for another's
    with ThreadPoolExecutor(max_workers=max(1, min(numba.get_num_threads(), n))) as pool:
        for n0 in range(0, packed.n_steps, BLOCK_STEPS):
            if should_stop is not None and should_stop():
                stopped = True
                break
            n1 = min(n0 + BLOCK_STEPS, packed.n_steps)
            draws = noise.next_block() if noisy else noise.block
            wind_draws = wind.block

            def stretch(
                c: int,
                n0: int = n0,
                n1: int = n1,
                draws: np.ndarray = draws,
                wind_draws: np.ndarray = wind_draws,
            ) -> None:
                # the case's sensor and turbulence draws of this stretch, only the rows it
                # reads, in its own thread (numpy fills them without the GIL)
                if sensed:
                    sensing.fill(c, n1 - n0)
                if turbulent:
                    wind.fill(c, n1 - n0)
                advance(
                    c, n0, n1, timing, plant, rotors, law, record, packed.pushes, draws,
                    wind.cases, wind_draws, outcome, sensing.cases,
                )  # fmt: skip

            running = np.flatnonzero(outcome.status == STATUS_RUNNING).tolist()
            list(pool.map(stretch, running))
            if progress is not None:
                progress(n1)
            if not (outcome.status == STATUS_RUNNING).any():
                break
    return BlockRun(
        outcome.status,
        outcome.steps,
        packed.acc,
        _kept(record),
        stopped,
        packed.outer.acc,
        sensing,
    )


def run_mujoco(
    packed: Packed,
    threads: int,
    keep: bool = False,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[int], None] | None = None,
) -> BlockRun:
    """Fly every case of `packed` on MuJoCo's batch stepping of its own compiled model."""
    import mujoco
    from mujoco.batch import Batch, SimulationError

    from btsmc.batch.mujoco_laws import LAYOUT_COLS, R_PSI, READ_COLS, between
    from btsmc.vehicle import BASE_BODY, ROTOR_ACTUATORS, SPIN_ACTUATORS

    n = packed.size
    ideal = np.array([c.scenario.actuation == "ideal" for c in packed.cases])
    models = []
    for case, is_ideal in zip(packed.cases, ideal, strict=True):
        m = copy.copy(case.model)
        m.opt.timestep = packed.dt
        set_mujoco_integrator(m, case.scenario.spec.integrator)
        if is_ideal:
            for name in ROTOR_ACTUATORS:
                m.actuator_ctrllimited[m.actuator(name).id] = 0
        models.append(m)
    m0 = models[0]
    rotor_ids = [m0.actuator(a).id for a in ROTOR_ACTUATORS]
    spin_ids = [m0.actuator(a).id for a in SPIN_ACTUATORS]
    if rotor_ids != [0, 1, 2, 3] or spin_ids != [4, 5, 6, 7]:
        raise ValueError("the model's actuators must be rotor1..rotor4 then spin1..spin4")
    joint = m0.body(BASE_BODY).jntadr[0]
    q0, v0 = int(m0.jnt_qposadr[joint]), int(m0.jnt_dofadr[joint])
    spin_dofs = [int(m0.jnt_dofadr[m0.joint(f"spin{i}").id]) for i in range(1, 5)]
    spin_dir = [-s for s in packed.cases[0].vehicle.yaw_signs]
    lay = np.array([q0, v0, *spin_dofs, *spin_dir], dtype=float)
    assert lay.shape == (LAYOUT_COLS,)
    drag = np.array(
        [[*c.vehicle.translational_drag, *c.vehicle.rotational_drag] for c in packed.cases]
    )
    batch = Batch(m0, n, threads)
    batch.set_models(models)
    batch.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
    qpos, qvel, ctrl = batch.bind("qpos"), batch.bind("qvel"), batch.bind("ctrl")
    qfrc = batch.bind("qfrc_applied")
    rd = np.zeros((n, READ_COLS))
    for i, case in enumerate(packed.cases):
        ini = case.scenario.initial_state()
        x, y, z, w = quat_from_euler(ini.phi, ini.theta, ini.psi)
        qpos[i, q0 : q0 + 7] = (0.0, 0.0, ini.z, w, x, y, z)
        qvel[i, v0 : v0 + 3] = (0.0, 0.0, ini.z_rate)
        qvel[i, v0 + 3 : v0 + 6] = body_from_euler_rates(
            ini.phi, ini.theta, ini.phi_rate, ini.theta_rate, ini.psi_rate
        )
        hover = packed.hover[i]
        for k in range(4):
            qvel[i, spin_dofs[k]] = spin_dir[k] * hover
            ctrl[i, spin_ids[k]] = spin_dir[k] * hover
        rd[i, R_PSI] = ini.psi  # the unwrap's previous psi
    batch.forward()
    plant = MujocoCases(lay, drag, qpos, qvel, ctrl, qfrc, batch.warning, rd)
    timing, law, rotors = _timing(packed), _law(packed), _rotors(packed)
    outcome, record = _outcome(packed), _record(packed, keep)
    status = outcome.status
    noise = _Noise(packed)
    noisy = bool(packed.noise_counts.any())
    draws = noise.block
    sensing = _sensing(packed)
    wind = _WindNoise(packed)
    wind_draws = wind.block
    stopped = False
    ids = None
    alive = n

    def call(k: int, check: bool, setup: bool) -> int:
        row = k % BLOCK_STEPS if noisy else 0
        wrow = k % BLOCK_STEPS if wind.turbulent else 0
        return between(
            k, check, setup, timing, plant, rotors, law, record, packed.pushes, draws, row,
            wind.cases, wind_draws, wrow, outcome, sensing.cases,
        )  # fmt: skip

    for k in range(packed.n_steps):
        if k % BLOCK_STEPS == 0:
            if should_stop is not None and should_stop():
                stopped = True
                break
            if progress is not None and k:
                progress(k)
            rows = min(BLOCK_STEPS, packed.n_steps - k)  # (the rows the run reads)
            draws, wind_draws = next_draws(noise, noisy, sensing, wind, draws, wind_draws, rows)
        now = call(k, k > 0, True)
        if now != alive:
            alive = now
            if not alive:
                break
            ids = np.flatnonzero(status == STATUS_RUNNING).astype(np.int32)
        try:
            batch.step(ids)
        except SimulationError as exc:
            status[exc.ids] = STATUS_FAILED
    else:
        call(packed.n_steps, True, False)
        if progress is not None:
            progress(packed.n_steps)
    return BlockRun(
        status, outcome.steps, packed.acc, _kept(record), stopped, packed.outer.acc, sensing
    )
