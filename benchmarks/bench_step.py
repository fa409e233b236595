"""Per-step speed and memory of the testbed, as ratios of a bare `mujoco.mj_step` loop.

Measured in one process, on the scenario's model (default: the bundled quadrotor through
scenarios/paper_step.yaml, BTSMC), at the scenario's time step, --repeat times. Steps/s are
the best run of each path; each ratio is the median over the repeats of the closed-loop rate
over the mean of the bare-loop runs just before and just after it (the machine is shared and
its speed drifts from one minute to the next; adjacent runs see the same machine). The MuJoCo
runs without and with the log go back to back, in alternating order, and "log on / off" is the
median of their ratios. Before timing, one short run of each path warms up (imports, numba's
cache of the BTSMC law, the first MCAP file):

  bare mj_step            mujoco.mj_step on the same model and time step, rotors at hover
  MuJoCo, no log          closed loop (reference, controller, mixer, plant, metrics), no recorder
  MuJoCo, MCAP log        the same with the scenario's MCAP log to a temp dir (its log block;
                          by default 1 kHz in zstd chunks, docs/scenarios.md#log)
  analytic, no log        the closed loop on the analytic plant (Eq. 12, RK4)

Targets: MuJoCo + MCAP >= 0.33 of bare; MCAP on / off >= 0.8. Peak memory: the peak
resident set of a fresh process flying a 10 s and a 600 s MuJoCo run with its MCAP log, at
--memory-timestep (default 1e-3 s, so that the 600 s run is 600,000 steps); target: the 600 s
run's peak <= 1.2 x the 10 s run's.

Usage: .venv/bin/python benchmarks/bench_step.py [--scenario FILE] [--seconds 2] [--repeat 15]
       [--controller btsmc|smc|pid] [--no-memory] [--json]
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco

from btsmc.simulation import simulate
from btsmc.sweep import scenario_with
from btsmc.vehicle import PROJECT_ROOT, load_model, vehicle_from_model

DEFAULT_SCENARIO = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
TARGET_LOGGED_OVER_BARE = 0.33
TARGET_LOG_ON_OVER_OFF = 0.8
TARGET_MEMORY_RATIO = 1.2


def bare_steps_per_s(model_path: Path, timestep_s: float, steps: int) -> float:
    """mujoco.mj_step alone, rotors held at hover."""
    model = load_model(model_path)
    model.opt.timestep = timestep_s
    data = mujoco.MjData(model)
    vehicle = vehicle_from_model(model, model_path)
    hover = vehicle.hover_speed_rad_s
    data.ctrl[0:4] = hover * hover
    data.ctrl[4:8] = [-s * hover for s in vehicle.yaw_signs]
    mujoco.mj_forward(model, data)
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for _ in range(steps):
        step(model, data)
    return steps / (time.perf_counter() - t0)


def closed_loop_steps_per_s(scenario, log_dir: Path | None) -> float:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    result = simulate(scenario, log=log_dir)
    wall = time.perf_counter() - t0
    if result.status != "ok":
        raise SystemExit(f"benchmark run {scenario.name} ended {result.status}: {result.message}")
    return result.steps / wall


def memory_child(args: argparse.Namespace) -> None:
    """In a fresh process: one MuJoCo run with its MCAP log; print peak RSS as JSON."""
    changes = _changes(args, "mujoco", args.memory_child)
    changes.update(timestep=args.memory_timestep, control_period=args.memory_timestep)
    scenario = scenario_with(args.scenario, changes)
    before = _rss_now_kib()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = simulate(scenario, log=None if args.no_log else Path(tmp))
        wall = time.perf_counter() - t0
        size = sum(p.stat().st_size for p in Path(tmp).iterdir())
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    print(
        json.dumps(
            {
                "duration_s": args.memory_child,
                "steps": result.steps,
                "status": result.status,
                "wall_s": wall,
                "rss_before_run_kib": before,
                "peak_rss_kib": peak,
                "log_bytes": size,
            }
        )
    )


def _rss_now_kib() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def _changes(args: argparse.Namespace, plant: str, duration: float) -> dict:
    changes: dict = {"plant": plant, "duration": duration}
    if args.controller:
        changes["controller"] = {"type": args.controller}
    if args.actuation:
        changes["actuation"] = args.actuation
    return changes


def _scenario(args: argparse.Namespace, plant: str, duration: float):  # type: ignore[no-untyped-def]
    return scenario_with(args.scenario, _changes(args, plant, duration))


def measure_memory(args: argparse.Namespace, seconds: float) -> dict:
    cmd = [
        sys.executable,
        __file__,
        "--scenario",
        str(args.scenario),
        "--memory-child",
        str(seconds),
        "--memory-timestep",
        str(args.memory_timestep),
    ]
    if args.controller:
        cmd += ["--controller", args.controller]
    if args.actuation:
        cmd += ["--actuation", args.actuation]
    if args.no_log:
        cmd += ["--no-log"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    p.add_argument("--controller", choices=("btsmc", "smc", "pid"), help="override the file's")
    p.add_argument("--actuation", choices=("rotors", "ideal"), help="override the file's")
    p.add_argument("--seconds", type=float, default=2.0, help="simulated time per timing run [s]")
    p.add_argument("--repeat", type=int, default=15, help="timing runs per path (best is kept)")
    p.add_argument("--no-memory", action="store_true", help="skip the peak-memory runs")
    p.add_argument("--memory-only", action="store_true", help="only the peak-memory runs")
    p.add_argument("--no-log", action="store_true", help="skip MCAP (timing row and memory runs)")
    p.add_argument("--memory-timestep", type=float, default=1e-3, help="[s] for the memory runs")
    p.add_argument("--memory-child", type=float, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()
    if args.memory_child is not None:
        memory_child(args)
        return

    if args.memory_only:
        short, long = measure_memory(args, 10.0), measure_memory(args, 600.0)
        print(
            json.dumps(
                {
                    "run_10s": short,
                    "run_600s": long,
                    "peak_ratio": round(long["peak_rss_kib"] / short["peak_rss_kib"], 4),
                }
            )
        )
        return
    mujoco_run = _scenario(args, "mujoco", args.seconds)
    analytic_run = _scenario(args, "analytic", args.seconds)
    steps = mujoco_run.n_steps
    rates: dict[str, float] = {"bare": 0.0, "mujoco": 0.0, "mujoco_mcap": 0.0, "analytic": 0.0}
    # ratios: each closed-loop run against the bare loop run just before and just after it,
    # the median over the repeats (the machine's speed drifts from one minute to the next)
    ratios: dict[str, list[float]] = {"mujoco": [], "mujoco_mcap": [], "analytic": []}
    on_off: list[float] = []
    paths = [("mujoco", mujoco_run, None), ("analytic", analytic_run, None)]
    if not args.no_log:
        paths.insert(1, ("mujoco_mcap", mujoco_run, "log"))

    def bare_now() -> float:
        rate = bare_steps_per_s(mujoco_run.model_path, mujoco_run.timestep_s, steps)
        rates["bare"] = max(rates["bare"], rate)
        return rate

    with tempfile.TemporaryDirectory() as tmp:
        # warm-up, untimed: imports, the compiled BTSMC law's load from numba's cache (or its
        # first compile), the first MCAP file; the timed runs measure the steady per-step cost
        for _, scenario, log in paths:
            warm = scenario_with(args.scenario, _changes(args, scenario.plant, 0.05))
            closed_loop_steps_per_s(warm, Path(tmp) if log else None)
        for repeat in range(args.repeat):
            # groups of runs between two bare runs: the MuJoCo runs without and with the log
            # back to back (their ratio is logging on / off), in alternating order, then analytic
            pair = [p for p in paths if p[0] != "analytic"]
            groups = [pair if repeat % 2 == 0 else pair[::-1], [paths[-1]]]
            before = bare_now()
            this: dict[str, float] = {}
            for group in groups:
                for key, scenario, log in group:
                    this[key] = closed_loop_steps_per_s(scenario, Path(tmp) if log else None)
                after = bare_now()
                for key, _, _ in group:
                    rates[key] = max(rates[key], this[key])
                    ratios[key].append(this[key] / (0.5 * (before + after)))
                before = after
            if "mujoco_mcap" in this:
                on_off.append(this["mujoco_mcap"] / this["mujoco"])
    median = statistics.median
    report: dict = {
        "scenario": mujoco_run.name,
        "controller": mujoco_run.controller,
        "actuation": mujoco_run.actuation,
        "timestep_s": mujoco_run.timestep_s,
        "steps_per_run": steps,
        "repeat": args.repeat,
        "steps_per_s": {k: round(v, 1) for k, v in rates.items()},
        "ratio_to_bare": {
            "bare": 1.0,
            **{k: round(median(v), 4) if v else 0.0 for k, v in ratios.items()},
        },
        "log_on_over_off": round(median(on_off), 4) if on_off else 0.0,
    }
    if not args.no_memory:
        short, long = measure_memory(args, 10.0), measure_memory(args, 600.0)
        report["memory"] = {
            "timestep_s": args.memory_timestep,
            "run_10s": short,
            "run_600s": long,
            "peak_ratio": round(long["peak_rss_kib"] / short["peak_rss_kib"], 4),
        }
    if args.json:
        print(json.dumps(report))
        return
    print(
        f"scenario {report['scenario']}: controller {report['controller']}, actuation "
        f"{report['actuation']}, dt {report['timestep_s']:g} s, {steps} steps per run, "
        f"{args.repeat} repeats (steps/s: best; x bare: median of adjacent ratios)"
    )
    names = {
        "bare": "bare mujoco.mj_step",
        "mujoco": "closed loop, MuJoCo, no log",
        "mujoco_mcap": "closed loop, MuJoCo, MCAP log",
        "analytic": "closed loop, analytic, no log",
    }
    print(f"{'path':<34}{'steps/s':>12}{'x bare':>10}")
    for key, label in names.items():
        print(f"{label:<34}{rates[key]:>12.0f}{report['ratio_to_bare'][key]:>10.3f}")
    ok = "ok" if report["ratio_to_bare"]["mujoco_mcap"] >= TARGET_LOGGED_OVER_BARE else "MISSED"
    print(
        f"MuJoCo + MCAP / bare: {report['ratio_to_bare']['mujoco_mcap']:.3f} (target >= {TARGET_LOGGED_OVER_BARE}: {ok})"
    )
    ok = "ok" if report["log_on_over_off"] >= TARGET_LOG_ON_OVER_OFF else "MISSED"
    print(
        f"MCAP log on / off:    {report['log_on_over_off']:.3f} (target >= {TARGET_LOG_ON_OVER_OFF}: {ok})"
    )
    if "memory" in report:
        mem = report["memory"]
        for key in ("run_10s", "run_600s"):
            m = mem[key]
            print(
                f"peak RSS, {m['duration_s']:g} s run ({m['steps']} steps, MCAP {m['log_bytes'] / 2**20:.1f} MiB): "
                f"{m['peak_rss_kib'] / 1024:.1f} MiB (before the run {m['rss_before_run_kib'] / 1024:.1f} MiB)"
            )
        ok = "ok" if mem["peak_ratio"] <= TARGET_MEMORY_RATIO else "MISSED"
        print(
            f"peak memory 600 s / 10 s: {mem['peak_ratio']:.3f} (target <= {TARGET_MEMORY_RATIO}: {ok})"
        )


if __name__ == "__main__":
    main()
