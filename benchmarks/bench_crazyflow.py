"""The batch engine against crazyflow, the fastest CPU peer we know, in one run.

crazyflow (JAX on the CPU) steps 1,024 worlds of its Crazyflie model at 500 Hz under its
Mellinger attitude law in one fused `sim.step(1000)` call. Our side is
benchmarks/sweep_pid_500hz.yaml: 1,024 cases of PID on the analytic plant (Eq. 12) at 500 Hz,
20 s each, with classic RK4 (the default), and benchmarks/sweep_pid_500hz_euler.yaml, the same
with `integrator: euler`; each run as a whole `btsmc sweep --engine batch` process (start-up,
compile-cache load, table and CSV included) and in-process on the warm compiled loop
(`btsmc.sweep.batch_engine.run_tasks`). Everything runs alternately --repeat times, so that all
see the same machine (the load average is recorded each round); every figure is drone-steps
(physics steps summed over worlds or cases) per second, and a ratio is ours / crazyflow's, the
median over the rounds' pairs.

The pairs are at equal integrator: crazyflow's default `Integrator.euler` is explicit Euler of
all states (one evaluation of its dynamics per step), as our `integrator: euler`; its
`Integrator.rk4` is classic RK4 (four evaluations per step), as ours
(docs/model.md#integrators). Our RK4 figure per dynamics evaluation is printed too.

crazyflow runs in its own virtual environment (JAX is no dependency of btsmc): --crazyflow-python
names its interpreter; without it the benchmark makes one under benchmarks/.crazyflow-venv with
`pip install crazyflow` (about 600 MB, once).

Usage: .venv/bin/python benchmarks/bench_crazyflow.py [--repeat 3] [--worlds 1024]
       [--steps 1000] [--jobs 2] [--crazyflow-python PATH] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from btsmc.vehicle import PROJECT_ROOT

SWEEP = PROJECT_ROOT / "benchmarks" / "sweep_pid_500hz.yaml"
SWEEP_EULER = PROJECT_ROOT / "benchmarks" / "sweep_pid_500hz_euler.yaml"
SWEEPS = {"rk4": SWEEP, "euler": SWEEP_EULER}
"""our sweep at each integrator"""
VENV = PROJECT_ROOT / "benchmarks" / ".crazyflow-venv"
RK4_EVALUATIONS = 4
"""dynamics evaluations per classic RK4 step"""
ROWS = (
    "crazyflow euler",
    "ours euler, whole process",
    "ours euler, warm",
    "crazyflow rk4",
    "ours rk4, whole process",
    "ours rk4, warm",
)

CRAZYFLOW_WORKER = r"""
import json, sys, time
import jax
import jax.numpy as jnp
from crazyflow.control import Control
from crazyflow.sim import Sim
from crazyflow.sim.integration import Integrator

worlds, steps, integrator = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
sim = Sim(n_worlds=worlds, control=Control.attitude, integrator=Integrator(integrator),
          freq=500, attitude_freq=500)
# a hover attitude command: [roll, pitch, yaw, collective thrust] per world and drone
cmd = jnp.zeros((worlds, 1, 4)).at[..., 3].set(0.3)
sim.attitude_control(cmd)
sim.step(steps)  # the JIT compile, not timed
jax.block_until_ready(sim.data)
sim.reset()
sim.attitude_control(cmd)
t0 = time.perf_counter()
sim.step(steps)
jax.block_until_ready(sim.data)
wall = time.perf_counter() - t0
print(json.dumps({"rate": worlds * steps / wall, "wall_s": wall, "jax": jax.__version__}))
"""


def crazyflow_python(given: str | None) -> str:
    """The interpreter of an environment with crazyflow, made under VENV when none is given."""
    if given:
        return given
    python = VENV / "bin" / "python"
    if not python.exists():
        print(f"making {VENV} with crazyflow (once) ...", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", "crazyflow"], check=True)
    return str(python)


def run_crazyflow(python: str, worlds: int, steps: int, integrator: str) -> dict[str, Any]:
    """crazyflow's drone-steps/s for one fused sim.step(steps) over `worlds` worlds."""
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    out = subprocess.run(
        [python, "-c", CRAZYFLOW_WORKER, str(worlds), str(steps), integrator],
        check=True,
        capture_output=True,
        text=True,
        env=env,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_ours_process(jobs: int, out: Path, sweep_file: Path = SWEEP) -> float:
    """Drone-steps/s of a whole `btsmc sweep --engine batch` process over `sweep_file`."""
    from btsmc.sweep import load_sweep

    steps = load_sweep(sweep_file).total_steps
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "btsmc", "sweep", str(sweep_file), "--engine", "batch",
         "--jobs", str(jobs), "--out", str(out), "--no-plot", "--json"],
        check=True,
        capture_output=True,
    )  # fmt: skip
    return steps / (time.perf_counter() - t0)


def run_ours_warm(jobs: int, sweep_file: Path = SWEEP) -> float:
    """Drone-steps/s of the batch engine in this process, its compiled loop already loaded."""
    from btsmc.sweep import load_sweep
    from btsmc.sweep.batch_engine import run_tasks

    sweep = load_sweep(sweep_file)
    t0 = time.perf_counter()
    run_tasks(sweep.tasks, lambda row: None, threads=jobs)
    return sweep.total_steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--worlds", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--crazyflow-python", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    python = crazyflow_python(args.crazyflow_python)

    from btsmc.sweep import load_sweep
    from btsmc.sweep.batch_engine import run_tasks

    for sweep_file in SWEEPS.values():  # load the compile cache
        run_tasks(load_sweep(sweep_file).tasks[:2], lambda row: None, threads=args.jobs)
    rows: dict[str, list[float]] = {name: [] for name in ROWS}
    loads: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            loads.append(os.getloadavg()[0])
            for integrator in ("euler", "rk4")[:: 1 if i % 2 == 0 else -1]:  # alternate the order
                rows[f"crazyflow {integrator}"].append(
                    run_crazyflow(python, args.worlds, args.steps, integrator)["rate"]
                )
                out = Path(tmp) / f"{integrator}{i}"
                rows[f"ours {integrator}, whole process"].append(
                    run_ours_process(args.jobs, out, SWEEPS[integrator])
                )
                rows[f"ours {integrator}, warm"].append(
                    run_ours_warm(args.jobs, SWEEPS[integrator])
                )

    def ratio(ours: str, theirs: str) -> float:
        return statistics.median(a / b for a, b in zip(rows[ours], rows[theirs], strict=True))

    result: dict[str, Any] = {
        "median_drone_steps_per_s": {k: statistics.median(v) for k, v in rows.items()},
        "runs": rows,
        "load_average_1min": loads,
    }
    for integrator in ("euler", "rk4"):
        for how in ("whole process", "warm"):
            key = f"ratio_{how.replace('whole ', '')}_{integrator}_vs_crazyflow_{integrator}"
            result[key] = ratio(f"ours {integrator}, {how}", f"crazyflow {integrator}")
    ours_rk4_warm = result["median_drone_steps_per_s"]["ours rk4, warm"]
    result["ours_rk4_warm_evaluations_per_s"] = ours_rk4_warm * RK4_EVALUATIONS
    result.update(jobs=args.jobs, worlds=args.worlds)
    if args.json:
        print(json.dumps(result))
        return
    print(f"{args.worlds} worlds / cases at 500 Hz, {args.jobs} threads, {args.repeat} rounds")
    print(f"  load average (1 min) at each round: {', '.join(f'{v:.2f}' for v in loads)}")
    for name, rates in rows.items():
        shown = ", ".join(f"{r / 1e6:.2f}" for r in rates)
        print(f"  {name:26s} {statistics.median(rates) / 1e6:6.2f} M drone-steps/s ({shown})")
    print("ours / crazyflow at equal integrator (median of the rounds' pairs):")
    for key in (k for k in result if k.startswith("ratio_")):
        print(f"  {key[6:]:40s} {result[key]:.2f}")
    print(
        f"  ours rk4 per dynamics evaluation (warm, {RK4_EVALUATIONS} evaluations/step): "
        f"{result['ours_rk4_warm_evaluations_per_s'] / 1e6:.2f} M/s; crazyflow euler "
        f"{result['median_drone_steps_per_s']['crazyflow euler'] / 1e6:.2f} M/s (1 a step)"
    )


if __name__ == "__main__":
    main()
