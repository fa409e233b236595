"""One run on the compiled engine: the rig's scenario packed as a batch of one case
(btsmc/batch/pack.py, the batch's own packing), flown by btsmc/batch/single.py's kernels in the
loop's chunks of CHUNK_STEPS steps (the stop flag and the progress at the same steps), the
logged samples written by the recorders on a writer thread (btsmc/single/samples.py), in the
order and with the results of btsmc/loop.py `run`.

How a run ends is the loop's: `ok`; `lost` with the flight envelope's own line (the rig's
`Envelope.check` on the kernel's last state); `failed` (a health check or a fatal MuJoCo
warning): the run is flown again on the per-case loop, without recorders, for the loop's exact
message, metrics and step (the batch does the same); `interrupted` by `should_stop` or a
signal, with the recorders closed as the loop closes them.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence

import numpy as np

from btsmc.batch.blocks import (
    BLOCK_STEPS,
    _law,
    _Noise,
    _record,
    _rotors,
    _sensing,
    _timing,
    _WindNoise,
    next_draws,
)
from btsmc.batch.mujoco_laws import LAYOUT_COLS, R_PSI, READ_COLS
from btsmc.batch.numba_target import ready_target
from btsmc.batch.pack import Case, metrics_of, pack
from btsmc.batch.single import (
    SAMPLE_DIAG,
    STOP_END,
    STOP_FAILED,
    STOP_LOST,
    STOP_WARNED,
    AnalyticRun,
    MujocoRun,
)
from btsmc.health import HealthError
from btsmc.loop import (
    CHUNK_STEPS,
    Rig,
    RunResult,
    RunStopped,
    VehicleLost,
    raised_outcome,
    run_info,
    stopped_outcome,
)
from btsmc.recorders.base import Recorder, RunSummary
from btsmc.single.extras import RowExtras
from btsmc.single.kernels import kernel_for
from btsmc.single.samples import ChunkWriter, SampleFeed, _state
from btsmc.vehicle import Vehicle

ENGINE = "compiled"


class _Failed(Exception):
    """The kernel stopped on a failed health check: the loop gives the exact outcome."""


def _diagnostics(rig: Rig, packed: object) -> tuple[np.ndarray, bool]:
    """The view of the law's memory that holds the controller's diagnostics, and whether the
    controller keeps them as a float64 array."""
    from btsmc.controllers.btsmc_law import N_DIAGNOSTICS, WEIGHTS

    controller = rig.controller
    assert controller is not None
    n = len(controller.diagnostic_names)
    p = packed
    if rig.scenario.controller == "btsmc":
        nodes = controller.params.rbf_nodes  # type: ignore[attr-defined]
        d0 = WEIGHTS + 4 * nodes
        assert n == 4 * N_DIAGNOSTICS
        view = p.bt_memory[0, d0 : d0 + n]  # type: ignore[attr-defined]
    else:  # PID: its four integrals; SMC: (surface, f_nominal) per channel
        view = p.integral[0, :n]  # type: ignore[attr-defined]
    return view, isinstance(controller.diagnostics, np.ndarray)


def _mujoco_run(rig: Rig) -> MujocoRun:
    from btsmc.single.mujoco_data import mj_step_address, time_view

    plant = rig.plant
    model, data = plant.model, plant.data  # type: ignore[attr-defined]
    q0, v0 = plant._qpos0, plant._dof0  # type: ignore[attr-defined]
    spin_dofs = plant._spin_dofs  # type: ignore[attr-defined]
    spin_dir = plant._spin_dir  # type: ignore[attr-defined]
    lay = np.array([q0, v0, *spin_dofs, *spin_dir], dtype=float)
    assert lay.shape == (LAYOUT_COLS,)
    v: Vehicle = plant.vehicle
    warnings = data.warning.number
    read = np.zeros(READ_COLS)
    read[R_PSI] = rig.scenario.initial_state().psi  # the unwrap's previous psi
    return MujocoRun(
        mj_step_address(),
        model._address,
        data._address,
        lay,
        np.array([*v.translational_drag, *v.rotational_drag]),
        data.qpos,
        data.qvel,
        data.ctrl,
        data.qfrc_applied,
        time_view(data),
        warnings,
        np.array(warnings, dtype=np.int32),
        read,
    )


def _analytic_run(packed: object) -> AnalyticRun:
    p = packed
    ini = p.initial[0]  # type: ignore[attr-defined]
    state = np.zeros(12)
    state[2], state[5] = ini[6], ini[7]
    state[6:12] = ini[0:6]
    hover = float(p.hover[0])  # type: ignore[attr-defined]
    return AnalyticRun(
        p.body[0],
        p.rotor[0],
        state,
        np.full(4, hover),
        np.zeros(1),  # type: ignore[attr-defined]
    )


def fly(
    rig: Rig,
    recorders: Sequence[Recorder] = (),
    *,
    controller_vehicle: Vehicle | None = None,
    rerun: Callable[[], RunResult],
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> RunResult:
    """Fly `rig` (a built-in controller, the default plant options) on the compiled engine.

    controller_vehicle: the vehicle of the controller's nominal model (default: the plant's);
    rerun: the same run on the per-case loop without recorders (for a failed run's exact
    outcome); progress, should_stop: as btsmc/loop.py `run` takes them."""
    wall0 = time.perf_counter()
    scenario, plant = rig.scenario, rig.plant
    vehicle = plant.vehicle
    controller = rig.controller
    assert controller is not None
    info = run_info(scenario, rig.diagnostic_names, vehicle.as_dict(), controller.params)
    info = dataclasses.replace(info, engine=ENGINE)
    case = Case(scenario, vehicle, controller_vehicle or vehicle)
    packed = pack([case])
    timing, law, rotors = _timing(packed), _law(packed), _rotors(packed)
    record = _record(packed, False)
    noise = _Noise(packed)
    noisy = bool(packed.noise_counts.any())
    diag, array_diag = _diagnostics(rig, packed)
    extras = RowExtras(rig, SAMPLE_DIAG + diag.shape[0])  # wind, a position path, sensors
    sensing, wind = _sensing(packed), _WindNoise(packed)
    drawing = noisy or sensing.on or wind.turbulent
    cols = SAMPLE_DIAG + diag.shape[0] + extras.cols
    rows = np.zeros((BLOCK_STEPS // packed.sub + 2, cols))
    last = np.zeros(cols)
    started: list[Recorder] = []
    writer: ChunkWriter | None = None
    status, message, exit_code = "ok", "", 0
    steps = 0
    acc = packed.acc
    try:
        for rec in recorders:
            rec.start(info)
            started.append(rec)
        hover = vehicle.hover_speed_rad_s
        plant.reset(scenario.initial_state(), (hover, hover, hover, hover))
        if started:
            from btsmc.single.bulk import bulk_feed  # the SDK's writer: loaded when logging

            feed = SampleFeed(
                [r.record for r in started], rig.references, rig.mixer, array_diag, extras
            )
            # the bulk path for a run without wind, a position path or sensors (whose topics
            # the Sample path writes), else the Sample path
            bulk = None
            if feed.extras is None:
                bulk = bulk_feed(started, info, law.refs[0], law.mix[0], feed.one)
            writer = ChunkWriter(bulk or feed)
        on_mujoco = scenario.plant == "mujoco"
        mj = _mujoco_run(rig) if on_mujoco else None
        an = None if on_mujoco else _analytic_run(packed)
        ready_target()  # numba's CPU target, without its BLAS probe's scipy.linalg import
        kernel = kernel_for(scenario.plant, packed.ctype)  # the flown law's machine code only
        draws, wind_draws = noise.block, wind.block
        n_steps = scenario.n_steps
        read_first = True
        drawn = -1  # the noise block drawn last
        # the loop's chunks: the stop flag and the progress at the same steps; each kernel call
        # within one block of noise draws
        for chunk0 in range(0, n_steps, CHUNK_STEPS):
            if should_stop is not None and should_stop():
                raise RunStopped
            chunk1 = min(chunk0 + CHUNK_STEPS, n_steps)
            n = chunk0
            while n < chunk1:
                if drawing and n // BLOCK_STEPS != drawn:
                    draws, wind_draws = next_draws(noise, noisy, sensing, wind, draws, wind_draws)
                    drawn = n // BLOCK_STEPS
                n1 = min(chunk1, (n // BLOCK_STEPS + 1) * BLOCK_STEPS)
                if mj is not None:
                    n, kept, code = kernel(
                        n, n1, read_first, timing, mj, rotors, law, record, packed.pushes,
                        draws, diag, rows, last, wind.cases, wind_draws, sensing.cases,
                        extras.slots,
                    )  # fmt: skip
                    read_first = False
                else:
                    n, kept, code = kernel(
                        n, n1, timing, an, rotors, law, record, packed.pushes, draws, diag,
                        rows, last, wind.cases, wind_draws, sensing.cases, extras.slots,
                    )  # fmt: skip
                steps = n
                if writer is not None:
                    writer.put(rows[:kept])
                if code == STOP_WARNED:
                    t = float(mj.time[0])  # type: ignore[union-attr]
                    plant._warnings.check(t)  # type: ignore[attr-defined]  # fatal: HealthError
                    read_first = True
                elif code == STOP_LOST:
                    v = last.tolist()
                    outer = extras.reference(v)  # the position loop's, with a path
                    ref = rig.references(v[0]) if outer is None else outer[0]
                    reason = rig.envelope.check(v[0], _state(v), ref)
                    raise VehicleLost(reason or f"t={v[0]:.3f} s: left the flight envelope")
                elif code == STOP_FAILED:
                    raise _Failed
                elif code != STOP_END:
                    raise RuntimeError(f"the compiled kernel stopped with code {code}")
            if progress is not None:
                progress(steps)
    except (_Failed, HealthError):
        status, exit_code = "failed", 3
    except VehicleLost as exc:
        status, message, exit_code = "lost", str(exc), 3
    except RunStopped:
        status, message, exit_code = stopped_outcome(should_stop)
    except BaseException as exc:  # Ctrl-C, SIGTERM's exception (cli/signals.py) or a bug
        status, message, exit_code = raised_outcome(exc)
        raise
    finally:
        try:
            if writer is not None:
                writer.close()
        finally:
            metrics = metrics_of(scenario, acc[0], packed.outer.acc[0], sensing, 0)
            if status == "failed" and exit_code == 3:
                again = rerun()
                status, steps, metrics = again.status, again.steps, again.metrics
                message, exit_code = again.message, again.exit_code
            wall = time.perf_counter() - wall0
            summary = RunSummary(status, steps, wall, metrics, message, exit_code)
            for rec in started:
                rec.close(summary)
    return RunResult.summarised(scenario, summary, engine=ENGINE)
