"""Speed of the batched engine (btsmc/batch/), as ratios of baselines measured in the same run.

(a) sweep: the pool engine (`btsmc sweep --engine pool`, --jobs workers) against the batch
    engine (btsmc.sweep.batch_engine.run_tasks, --jobs threads) on the same sweep:
    benchmarks/sweep_paper_step_2s.yaml (BTSMC, paper_step on the analytic plant, 2 s at 1e-4 s,
    perturbed vehicles) cut to --cases cases. Steps/s of each, run alternately --repeat times;
    the ratio is the median of the adjacent pairs' ratios. The two tables are compared (every
    metric, every case). Target: batch / pool >= 20.
(b) MuJoCo: bare `mujoco.batch.Batch` stepping of the bundled model (rotors at hover, one
    `step()` call per physics step from Python, as the engine makes) against the batch engine
    flying scenarios/btsmc_rotors_step.yaml on the same model, same number of simulations and
    threads, for --mujoco-seconds. Alternated --mujoco-repeat times in short runs (the machine's
    speed drifts: adjacent runs see the same machine); median ratio. Target >= 0.7. The
    bare rate with all the steps in one `step(nstep=n)` call is printed too (the ceiling with no
    control between steps).
(c) scaling: the batch engine's steps/s on the analytic plant (BTSMC, paper_step, 4096 steps)
    for each batch size and thread count, and the memory per simulation: the engine's arrays
    (numpy, traced) per case, and on MuJoCo the batch's state row plus each case's own
    compiled model (mj_sizeModel).
(d) wind: the batch engine's throughput with wind on against off (docs/wind.md#cost): the
    same --cases BTSMC cases (seeds 0..cases-1, --jobs threads) without a `wind:` block and with
    scenarios/rotors_wind.yaml's (3 m/s mean, moderate Dryden turbulence, the gust moved inside
    the run), alternately --repeat times, on the analytic plant (paper_step under `rotors`,
    --wind-seconds) and on MuJoCo (rotors_wind's step, --mujoco-seconds); the median of the
    adjacent pairs' ratios wind / still.

Before timing, each path runs once (numba's cached machine code loads, the pool's workers'
imports are not cached across runs and are part of the pool's time, as a user sees it).

Usage: .venv/bin/python benchmarks/bench_batch.py [--cases 32] [--jobs 2] [--repeat 3]
       [--mujoco-nsim 64] [--mujoco-seconds 0.1] [--mujoco-repeat 9] [--sizes 16,64,256,1024] [--threads 1,2]
       [--wind-seconds 0.4096] [--skip sweep,mujoco,scaling,wind] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import yaml

from btsmc.batch import run_batch
from btsmc.batch.api import make_cases, run_cases
from btsmc.batch.blocks import run_mujoco
from btsmc.batch.pack import pack
from btsmc.sweep import load_sweep, run_sweep, scenario_with
from btsmc.sweep.batch_engine import run_tasks
from btsmc.vehicle import PROJECT_ROOT, load_model

SWEEP = PROJECT_ROOT / "benchmarks" / "sweep_paper_step_2s.yaml"
MUJOCO_SCENARIO = PROJECT_ROOT / "scenarios" / "btsmc_rotors_step.yaml"
STEP_SCENARIO = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
WIND_SCENARIO = PROJECT_ROOT / "scenarios" / "rotors_wind.yaml"


def _sweep_file(cases: int, out: Path) -> Path:
    data = yaml.safe_load(SWEEP.read_text())
    data["base"] = str((SWEEP.parent / data["base"]).resolve())
    data["samples"] = cases
    path = out / "sweep.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _metric_columns(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if not k.startswith("_")}


def bench_sweep(cases: int, jobs: int, repeat: int) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        sweep = load_sweep(_sweep_file(cases, Path(tmp)))
    steps = sweep.total_steps
    run_tasks(sweep.tasks[:2], lambda r: None, threads=jobs)  # load the compiled loop
    pool_rates, batch_rates, ratios = [], [], []
    tables_equal = True
    for _ in range(repeat):
        t0 = time.perf_counter()
        pool = run_sweep(sweep, jobs=jobs, engine="pool")
        pool_rate = steps / (time.perf_counter() - t0)
        rows: list[dict[str, Any]] = []
        t0 = time.perf_counter()
        run_tasks(sweep.tasks, rows.append, threads=jobs)
        batch_rate = steps / (time.perf_counter() - t0)
        rows.sort(key=lambda r: r["case"])
        tables_equal = tables_equal and [_metric_columns(r) for r in pool.rows] == [
            _metric_columns(r) for r in rows
        ]
        pool_rates.append(pool_rate)
        batch_rates.append(batch_rate)
        ratios.append(batch_rate / pool_rate)
    return {
        "cases": cases,
        "steps": steps,
        "pool_steps_per_s": max(pool_rates),
        "batch_steps_per_s": max(batch_rates),
        "ratio_median": statistics.median(ratios),
        "ratios": ratios,
        "tables_equal": tables_equal,
    }


def _bare_mujoco(model: mujoco.MjModel, nsim: int, threads: int, steps: int, one_call: bool):
    from mujoco.batch import Batch

    from btsmc.vehicle import vehicle_from_model

    v = vehicle_from_model(model, Path("<compiled>"))
    hover = v.hover_speed_rad_s
    t0 = time.perf_counter()
    batch = Batch(model, nsim, threads)
    ctrl = batch.bind("ctrl")
    ctrl[:, 0:4] = hover * hover
    ctrl[:, 4:8] = [-s * hover for s in v.yaw_signs]
    if one_call:
        batch.step(nstep=steps)
    else:
        for _ in range(steps):
            batch.step()
    return nsim * steps / (time.perf_counter() - t0)


def bench_mujoco(nsim: int, threads: int, seconds: float, repeat: int) -> dict[str, Any]:
    sc = scenario_with(MUJOCO_SCENARIO, {"duration": seconds})
    model = load_model(sc.model_path)
    model.opt.timestep = sc.timestep_s
    steps = sc.n_steps
    cases = make_cases([sc] * nsim, models=model)
    run_mujoco(pack(cases[:2]), threads)  # load the compiled loop
    bare_rates, engine_rates, ratios = [], [], []
    for _ in range(repeat):
        bare = _bare_mujoco(model, nsim, threads, steps, one_call=False)
        t0 = time.perf_counter()
        run_mujoco(pack(cases), threads)
        engine = nsim * steps / (time.perf_counter() - t0)
        bare_rates.append(bare)
        engine_rates.append(engine)
        ratios.append(engine / bare)
    one_call = _bare_mujoco(model, nsim, threads, steps, one_call=True)
    m = cases[0].model
    from mujoco.batch import Batch

    row_bytes = Batch(m, 1, 1).state.nbytes
    return {
        "nsim": nsim,
        "threads": threads,
        "steps": steps,
        "bare_steps_per_s": max(bare_rates),
        "engine_steps_per_s": max(engine_rates),
        "ratio_median": statistics.median(ratios),
        "ratios": ratios,
        "bare_one_call_steps_per_s": one_call,
        "bytes_per_sim": {"state_row": row_bytes, "own_model": mujoco.mj_sizeModel(m)},
    }


def bench_scaling(sizes: list[int], threads: list[int]) -> list[dict[str, Any]]:
    sc = scenario_with(STEP_SCENARIO, {"duration": 0.4096})
    model = load_model(sc.model_path)
    out = []
    for n in sizes:
        cases = make_cases([sc] * n, models=model)
        for th in threads:
            run_cases(cases[:2], threads=th)
            tracemalloc.start()
            t0 = time.perf_counter()
            res = run_cases(cases, threads=th, keep=())
            wall = time.perf_counter() - t0
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            out.append(
                {
                    "cases": n,
                    "threads": th,
                    "steps_per_s": res.steps / wall,
                    "traced_bytes_per_case": peak / n,
                }
            )
    return out


def _wind_cases(base: Path, seconds: float, cases: int, wind: Any) -> list[Any]:
    """`cases` BTSMC cases of `base` under `rotors`, `seconds` long, seeds 0..cases-1, with
    `wind` (its gust moved to half way) or without (None)."""
    if wind is not None:
        wind = {**wind, "gusts": [{**wind["gusts"][0], "start": seconds / 2}]}
    changes = {"duration": seconds, "actuation": "rotors", "wind": wind}
    return [scenario_with(base, {**changes, "seed": i}) for i in range(cases)]


def _batch_rate(scenarios: list[Any], threads: int) -> float:
    t0 = time.perf_counter()
    result = run_batch(scenarios, threads=threads, keep=())
    wall = time.perf_counter() - t0
    assert result.per_case == [] and all(r.status == "ok" for r in result.results)
    return sum(s.n_steps for s in scenarios) / wall


def bench_wind(plant: str, seconds: float, cases: int, threads: int, repeat: int) -> dict[str, Any]:
    wind = yaml.safe_load(WIND_SCENARIO.read_text())["wind"]
    base = STEP_SCENARIO if plant == "analytic" else WIND_SCENARIO
    still, windy = _wind_cases(base, seconds, cases, None), _wind_cases(base, seconds, cases, wind)
    _batch_rate(still[:2], threads), _batch_rate(windy[:2], threads)  # load the kernels
    still_rates, wind_rates = [], []
    for _ in range(repeat):
        still_rates.append(_batch_rate(still, threads))
        wind_rates.append(_batch_rate(windy, threads))
    return {
        "plant": plant,
        "cases": cases,
        "threads": threads,
        "steps_per_case": still[0].n_steps,
        "still_steps_per_s": statistics.median(still_rates),
        "wind_steps_per_s": statistics.median(wind_rates),
        "ratios": [w / s for w, s in zip(wind_rates, still_rates, strict=True)],
        "ratio_median": statistics.median(
            w / s for w, s in zip(wind_rates, still_rates, strict=True)
        ),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=32)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--mujoco-repeat", type=int, default=9)
    ap.add_argument("--mujoco-nsim", type=int, default=64)
    ap.add_argument("--mujoco-seconds", type=float, default=0.1)
    ap.add_argument("--sizes", default="16,64,256,1024")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--wind-seconds", type=float, default=0.4096)
    ap.add_argument(
        "--skip", default="", help="comma list of parts to skip: sweep,mujoco,scaling,wind"
    )
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    skip = set(filter(None, args.skip.split(",")))
    report: dict[str, Any] = {}
    if "sweep" not in skip:
        s = report["sweep"] = bench_sweep(args.cases, args.jobs, args.repeat)
        print(
            f"(a) sweep, {s['cases']} cases, {s['steps']} steps: pool "
            f"{s['pool_steps_per_s']:,.0f} steps/s, batch {s['batch_steps_per_s']:,.0f} steps/s, "
            f"batch/pool {s['ratio_median']:.1f} (median of {len(s['ratios'])}; target >= 20); "
            f"tables equal: {s['tables_equal']}",
            flush=True,
        )
    if "mujoco" not in skip:
        m = report["mujoco"] = bench_mujoco(
            args.mujoco_nsim, args.jobs, args.mujoco_seconds, args.mujoco_repeat
        )
        print(
            f"(b) MuJoCo, nsim {m['nsim']}, {m['threads']} threads, {m['steps']} steps: bare "
            f"mujoco.batch {m['bare_steps_per_s']:,.0f} sim-steps/s, engine "
            f"{m['engine_steps_per_s']:,.0f}, engine/bare {m['ratio_median']:.2f} (target >= 0.7);"
            f" bare in one step(nstep) call {m['bare_one_call_steps_per_s']:,.0f}; bytes per sim:"
            f" state row {m['bytes_per_sim']['state_row']}, own model "
            f"{m['bytes_per_sim']['own_model']}",
            flush=True,
        )
    if "scaling" not in skip:
        sizes = [int(x) for x in args.sizes.split(",")]
        threads = [int(x) for x in args.threads.split(",")]
        rows = report["scaling"] = bench_scaling(sizes, threads)
        print("(c) analytic scaling (BTSMC, 4096 steps per case):")
        for r in rows:
            print(
                f"    {r['cases']:5d} cases, {r['threads']} threads: "
                f"{r['steps_per_s']:,.0f} steps/s, {r['traced_bytes_per_case']:,.0f} B per case"
            )
    if "wind" not in skip:
        report["wind"] = [
            bench_wind("analytic", args.wind_seconds, args.cases, args.jobs, args.repeat),
            bench_wind("mujoco", args.mujoco_seconds, args.cases, args.jobs, args.repeat),
        ]
        print(f"(d) wind on against off, BTSMC, {args.cases} cases, {args.jobs} threads:")
        for w in report["wind"]:
            print(
                f"    {w['plant']}, {w['steps_per_case']} steps per case: still "
                f"{w['still_steps_per_s']:,.0f} steps/s, wind {w['wind_steps_per_s']:,.0f} "
                f"steps/s, wind/still {w['ratio_median']:.2f} (median of "
                + ", ".join(f"{r:.2f}" for r in w["ratios"])
                + ")",
                flush=True,
            )
    if args.json:
        print(json.dumps(report, default=lambda o: float(o) if isinstance(o, np.floating) else o))


if __name__ == "__main__":
    main()
