"""Batch throughput with sensors and the estimator on against off, in one run, as a ratio.

The batch engine (btsmc.batch.api.run_batch) flies --cases copies of scenarios/rotors_sensors.yaml
(BTSMC, seeds 0..cases-1) for --seconds on one plant, once as the file is (the MEMS IMU,
altimeter, heading, 2 ms latency, the complementary estimator) and once with `sensors:` and
`estimator:` removed (the true state). The two are run alternately --repeat times (the machine's
speed drifts: adjacent runs see the same machine) after one untimed run each (numba's cached
machine code loads); the ratio is the median of the adjacent pairs' ratios of physics steps per
second, sensing on / off. Target >= 0.6 (docs/sensing.md#the-batch-engine). The same ratio in
steps per CPU second of the process (cpu_ratio_on_over_off) swings less on a shared machine.
With --wind, the "on" cases are scenarios/rotors_sensors_wind.yaml (the same sensors, plus a
3 m/s mean wind, moderate Dryden turbulence and a gust: everything on) and the "off" ones have
`sensors:`, `estimator:` and `wind:` removed.

Usage: .venv/bin/python benchmarks/bench_sensing.py [--plant analytic|mujoco] [--cases 32]
       [--seconds 2.0] [--repeat 3] [--threads 2] [--wind] [--estimator ekf] [--json]

--estimator flies the "on" cases with that estimator instead of the file's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from btsmc.batch.api import run_batch
from btsmc.scenario import load_scenario
from btsmc.vehicle import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "rotors_sensors.yaml"
WINDY = PROJECT_ROOT / "scenarios" / "rotors_sensors_wind.yaml"
TARGET = 0.6


def _steps_per_s(scenarios: list, threads: int) -> tuple[float, float]:
    """Physics steps per second of wall time and per CPU second of this process (all its
    threads: on a machine shared with other jobs the CPU time swings less than the wall time)."""
    t0, c0 = time.perf_counter(), time.process_time()
    result = run_batch(scenarios, threads=threads, keep=())
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert result.per_case == [] and result.rerun == [], "the batch must fly every case"
    return result.steps / wall, result.steps / max(cpu, 1e-9)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plant", default="analytic", choices=("analytic", "mujoco"))
    ap.add_argument("--cases", type=int, default=32)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--wind", action="store_true", help="wind on too (everything on)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument(
        "--estimator", default=None, choices=("complementary", "ekf"), help="default: the file's"
    )
    args = ap.parse_args()
    changes: dict = {"duration": args.seconds, "plant": args.plant}
    if args.estimator is not None:
        changes["estimator.type"] = args.estimator
    if args.wind:  # the file's gust starts at 5 s: move it into the run
        gust = [{"start": 0.5 * args.seconds, "duration": 0.2, "amplitude": [4.0, 0.0, 0.0]}]
        changes["wind.gusts"] = gust
    base = load_scenario(WINDY if args.wind else SCENARIO).derive(**changes)
    on = [base.derive(seed=i) for i in range(args.cases)]
    stripped = {"sensors": None, "estimator": None, **({"wind": None} if args.wind else {})}
    off = [sc.derive(**stripped) for sc in on]
    _steps_per_s(on[:2], args.threads)  # untimed: the compiled code loads
    _steps_per_s(off[:2], args.threads)
    rates_on, rates_off, cpu_on, cpu_off = [], [], [], []
    for _ in range(args.repeat):
        for rates, cpu, cases in ((rates_off, cpu_off, off), (rates_on, cpu_on, on)):
            wall_rate, cpu_rate = _steps_per_s(cases, args.threads)
            rates.append(wall_rate)
            cpu.append(cpu_rate)
    ratio = statistics.median(a / b for a, b in zip(rates_on, rates_off, strict=True))
    cpu_ratio = statistics.median(a / b for a, b in zip(cpu_on, cpu_off, strict=True))
    out = {
        "plant": args.plant,
        "wind": args.wind,
        "estimator": args.estimator,
        "cases": args.cases,
        "seconds": args.seconds,
        "threads": args.threads,
        "steps_per_s_off": rates_off,
        "steps_per_s_on": rates_on,
        "ratio_on_over_off": ratio,
        "cpu_ratio_on_over_off": cpu_ratio,
        "target": TARGET,
        "met": ratio >= TARGET,
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"{args.plant}, {args.cases} cases x {args.seconds} s, {args.threads} threads")
    for label, rates in (("off", rates_off), ("on", rates_on)):
        print(f"  sensing {label:3s}: " + ", ".join(f"{r:,.0f}" for r in rates) + " steps/s")
    print(f"  on / off: {ratio:.3f} (target >= {TARGET}: {'met' if out['met'] else 'MISSED'})")
    print(f"  on / off in steps per CPU second of the process: {cpu_ratio:.3f}")


if __name__ == "__main__":
    main()
