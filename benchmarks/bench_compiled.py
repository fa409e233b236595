"""A single run on the compiled engine (btsmc/single/, docs/engines.md) against a bare
`mujoco.mj_step` loop on the same model and time step, measured in one run.

  bare mj_step                  mujoco.mj_step in a Python loop, rotors at hover, in this
                                process: the mean of one run before and one after each group
  btsmc run, MuJoCo, logged     a whole `btsmc run` process (start-up, numba's cache, the MCAP
                                log) flying the scenario for --seconds on MuJoCo with rotors:
                                physics steps / the process's wall time
  btsmc run, MuJoCo, --no-log   the same without the log
  btsmc run, analytic, logged   the same on the analytic plant: steps / wall time of the
                                process, and steps / the run's own wall_s (in the process,
                                after start-up)
  btsmc run, analytic, --no-log the same without the log: steps / the run's wall_s (the
                                kernel's own speed, what bounds the logged analytic run)
  --with-loop                   also the two MuJoCo processes with --engine loop (before/after)

Then: the peak resident memory of a fresh process flying a 10 s and a 600 s logged MuJoCo run on
the compiled engine at --memory-timestep (benchmarks/bench_step.py's memory child), and whether a
2 s logged run's MCAP holds the loop's messages (topics, log times, bytes, message by message,
read with the mcap reader); the Foxglove SDK's log call, the one per-message call left on the
compiled engine's bulk log path (btsmc/single/bulk.py): this thread's CPU per message, logging
a 4 s analytic run's tracking and diagnostics messages again, uncompressed, lz4 and zstd (the
default: the SDK compresses a full chunk inside the log call that fills it); and the first-run
cost of a 0.1 s run with a cold numba cache (an empty NUMBA_CACHE_DIR) and a warm one.

Targets: logged MuJoCo process >= 0.8 of bare, --no-log >= 0.9, a logged analytic run >= 1 M
steps/s, memory 600 s / 10 s <= 1.2, the log's messages identical.

The bulk log path (2026-12-18, load average 6 to 14 on the 2-core machine; docs/engines.md,
Speed, has the whole table): the logged 40 s analytic run 47,790 -> 66,766 steps/s in the run
and 27,976 -> 35,905 as a process (`--seconds 40 --json`), 30,423 -> 44,073 and 16,054 ->
22,540 pinned (`taskset -c 0 ... --no-memory --json`), the unlogged one 62,883 in the pinned
run; the SDK's log call 1.12 us of CPU per message uncompressed, 1.52 lz4, 4.95 zstd. The
1 M steps/s target is missed: the unlogged kernel itself takes 1.5 to 1.9 us of CPU a step.
Back to back pinned at load average about 2.5: analytic logged in-run 192,253 -> 224,338
steps/s (process 115,310 -> 123,426; unlogged 367,219), MuJoCo logged 0.51 -> 0.78 of bare.

Usage: .venv/bin/python benchmarks/bench_compiled.py [--scenario FILE] [--seconds 40]
       [--repeat 1] [--with-loop] [--no-memory] [--json]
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

from bench_step import bare_steps_per_s, measure_memory

from btsmc.sweep import scenario_with
from btsmc.vehicle import PROJECT_ROOT

DEFAULT_SCENARIO = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
TARGETS = {"mujoco_logged": 0.8, "mujoco_no_log": 0.9}
TARGET_ANALYTIC_STEPS_S = 1_000_000
TARGET_MEMORY_RATIO = 1.2


def _scenario_file(base: Path, plant: str, seconds: float, folder: Path) -> tuple[Path, int]:
    sc = scenario_with(base, {"plant": plant, "actuation": "rotors", "duration": seconds})
    path = folder / f"{plant}_{seconds:g}s.yaml"
    path.write_text(sc.text, encoding="utf-8")
    return path, sc.n_steps


def _process(
    file: Path, log_dir: Path | None, engine: str, env: dict[str, str] | None = None
) -> dict:
    """One whole `btsmc run` process: its wall time [s] and its --json line."""
    cmd = [sys.executable, "-m", "btsmc", "run", str(file), "--json", "--engine", engine]
    cmd += ["--log-dir", str(log_dir)] if log_dir is not None else ["--no-log"]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
    wall = time.perf_counter() - t0
    return {"process_s": wall, **json.loads(out.stdout.splitlines()[-1])}


def _messages(path: str) -> list[tuple[str, int, int, bytes]]:
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return [
            (c.topic, m.log_time, m.publish_time, bytes(m.data))
            for _, c, m in make_reader(f).iter_messages(log_time_order=False)
        ]


def same_log(base: Path, folder: Path) -> dict:
    """A 2 s logged MuJoCo BTSMC run on both engines: are the MCAP messages identical?"""
    from btsmc.simulation import simulate

    sc = scenario_with(base, {"plant": "mujoco", "actuation": "rotors", "duration": 2.0})
    loop = simulate(sc, log=folder, engine="loop")
    compiled = simulate(sc, log=folder, engine="compiled")
    a, b = _messages(loop.log), _messages(compiled.log)  # type: ignore[arg-type]
    first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
    return {"messages": len(a), "identical": a == b, "first_difference": first}


def sdk_log_cost(base: Path, folder: Path) -> dict:
    """The Foxglove SDK's raw log call, the one per-message call left on the compiled engine's
    bulk log path (btsmc/single/bulk.py): this thread's CPU per message [us], logging again the
    /quad/tracking and /quad/diagnostics messages of a 4 s logged analytic run (read back with
    the mcap reader) into a fresh McapLog, for each chunk compression (the SDK compresses a
    full chunk inside the log call that fills it)."""
    from mcap.reader import make_reader

    import foxglove
    from btsmc.recorders.mcap import McapLog
    from btsmc.simulation import simulate

    sc = scenario_with(base, {"plant": "analytic", "actuation": "rotors", "duration": 4.0})
    run = simulate(sc, log=folder, engine="compiled")
    topics = ["/quad/tracking", "/quad/diagnostics"]
    with open(run.log, "rb") as f:  # type: ignore[arg-type]
        messages = [
            (schema, channel.topic, bytes(m.data), m.log_time)
            for schema, channel, m in make_reader(f).iter_messages(
                topics=topics, log_time_order=False
            )
        ]
    cost = {}
    for compression in (None, "lz4", "zstd"):
        log = McapLog(folder / f"sdk_cost_{compression}.mcap", compression=compression)
        log.open()
        calls = {}
        for schema, topic, _, _ in messages:
            if topic not in calls:
                sdk_schema = foxglove.Schema(
                    name=schema.name, encoding=schema.encoding, data=schema.data
                )
                calls[topic] = foxglove.Channel(
                    topic, schema=sdk_schema, message_encoding="ros1", context=log.context
                ).base.log
        plan = [(calls[topic], data, ns) for _, topic, data, ns in messages]
        cpu0 = time.thread_time()
        for call, data, ns in plan:
            call(data, ns)
        log.flush()
        cost[compression or "none"] = (time.thread_time() - cpu0) / len(plan) * 1e6
        log.close()
    return {"messages": len(messages), "us_per_message": {k: round(v, 2) for k, v in cost.items()}}


def first_run(file: Path) -> dict:
    """A 0.1 s --no-log run in a fresh process with a cold numba cache, then with it warm."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = _process(file, None, "compiled", env)["process_s"]
        warm = _process(file, None, "compiled", env)["process_s"]
    loop = _process(file, None, "loop")["process_s"]
    return {"cold_cache_s": cold, "warm_cache_s": warm, "loop_s": loop}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    p.add_argument("--seconds", type=float, default=40.0, help="simulated time per run [s]")
    p.add_argument("--repeat", type=int, default=1, help="groups of runs (medians are kept)")
    p.add_argument("--with-loop", action="store_true", help="also the loop engine's processes")
    p.add_argument("--no-memory", action="store_true", help="skip the peak-memory runs")
    p.add_argument("--memory-timestep", type=float, default=1e-3, help="[s] for the memory runs")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()
    rows: dict[str, list[float]] = {}
    rates: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        mj_file, steps = _scenario_file(args.scenario, "mujoco", args.seconds, folder)
        an_file, an_steps = _scenario_file(args.scenario, "analytic", args.seconds, folder)
        short, _ = _scenario_file(args.scenario, "mujoco", 0.1, folder)
        short_analytic, _ = _scenario_file(args.scenario, "analytic", 0.1, folder)
        model = scenario_with(mj_file, {}).model_path
        dt = scenario_with(mj_file, {}).timestep_s
        for warm in (short, short_analytic):  # warm the numba cache of this tree
            _process(warm, folder, "compiled")
        runs = [
            ("mujoco_logged", mj_file, folder, "compiled", steps),
            ("mujoco_no_log", mj_file, None, "compiled", steps),
        ]
        if args.with_loop:
            runs += [
                ("loop_mujoco_logged", mj_file, folder, "loop", steps),
                ("loop_mujoco_no_log", mj_file, None, "loop", steps),
            ]
        bare_n = min(steps, 200_000)
        for _ in range(args.repeat):
            before = bare_steps_per_s(model, dt, bare_n)
            for key, file, log, engine, n in runs:
                got = _process(file, log, engine)
                rates.setdefault(key, []).append(n / got["process_s"])
                after = bare_steps_per_s(model, dt, bare_n)
                rows.setdefault(key, []).append(n / got["process_s"] / (0.5 * (before + after)))
                rates.setdefault("bare", []).append(0.5 * (before + after))
                before = after
            got = _process(an_file, folder, "compiled")
            rates.setdefault("analytic_logged_process", []).append(an_steps / got["process_s"])
            rates.setdefault("analytic_logged_in_run", []).append(an_steps / got["wall_s"])
            got = _process(an_file, None, "compiled")
            rates.setdefault("analytic_no_log_in_run", []).append(an_steps / got["wall_s"])
        log_check = same_log(args.scenario, folder)
        log_cost = sdk_log_cost(args.scenario, folder)
        start = first_run(short)
    median = statistics.median
    report: dict = {
        "seconds": args.seconds,
        "steps": steps,
        "timestep_s": dt,
        "steps_per_s": {k: round(median(v)) for k, v in rates.items()},
        "ratio_to_bare": {k: round(median(v), 4) for k, v in rows.items()},
        "log": log_check,
        "sdk_log_call": log_cost,
        "first_run": {k: round(v, 2) for k, v in start.items()},
        "load_average": os.getloadavg(),
    }
    if not args.no_memory:
        ns = argparse.Namespace(
            scenario=args.scenario,
            controller=None,
            actuation="rotors",
            memory_timestep=args.memory_timestep,
            no_log=False,
        )
        short_m, long_m = measure_memory(ns, 10.0), measure_memory(ns, 600.0)
        report["memory"] = {
            "run_10s_peak_kib": short_m["peak_rss_kib"],
            "run_600s_peak_kib": long_m["peak_rss_kib"],
            "peak_ratio": round(long_m["peak_rss_kib"] / short_m["peak_rss_kib"], 4),
        }
    if args.json:
        print(json.dumps(report))
        return
    print(
        f"{args.seconds:g} s runs, dt {dt:g} s ({steps} steps), load average "
        f"{report['load_average'][0]:.1f}; steps/s and x bare: medians of {args.repeat}"
    )
    for key, value in report["steps_per_s"].items():
        ratio = report["ratio_to_bare"].get(key)
        target = TARGETS.get(key)
        mark = (
            ""
            if target is None
            else f"  (target >= {target}: {'ok' if ratio >= target else 'MISSED'})"
        )
        print(f"  {key:<26}{value:>12,} steps/s" + (f"  {ratio:.3f} x bare{mark}" if ratio else ""))
    a = report["steps_per_s"]["analytic_logged_in_run"]
    print(
        f"  analytic in-run target >= {TARGET_ANALYTIC_STEPS_S:,}: {'ok' if a >= TARGET_ANALYTIC_STEPS_S else 'MISSED'}"
    )
    print(f"  log vs loop: {log_check}")
    print(f"  the SDK's log call, CPU per message by chunk compression [us]: {log_cost}")
    print(f"  first run, 0.1 s --no-log process: {report['first_run']}")
    if "memory" in report:
        m = report["memory"]
        ok = "ok" if m["peak_ratio"] <= TARGET_MEMORY_RATIO else "MISSED"
        print(f"  memory 600 s / 10 s: {m['peak_ratio']:.3f} ({m}) target <= 1.2: {ok}")


if __name__ == "__main__":
    main()
