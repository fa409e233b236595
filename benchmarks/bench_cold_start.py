"""The first batch sweep after an install against a warm one: what numba's compile costs a user.

Each run is a fresh process (`python -m btsmc sweep FILE --no-plot --jobs J`, the default batch
engine) timed from start to exit, on benchmarks/sweep_cold_start.yaml (120 cases x 4 s, BTSMC on
the analytic plant, perturbed vehicles). A cold run gets a new, empty NUMBA_CACHE_DIR, as after
an install: every kernel the sweep calls is compiled (and written to that cache); a warm run
reuses the cache the cold run before it left, so it only loads the machine code. The pairs
alternate --repeat times (the machine is shared: adjacent runs see the same load); the report
gives each run's wall time and CPU time (user + system of the child, all its threads: on a busy
machine the wall time also counts the waits for a core, the CPU time does not), the medians, and
the extra of the first run (the median of cold - warm over the pairs). Python's own bytecode
caches are warm in both (an install compiles them). Target: extra wall time <= 3 s.

Usage: .venv/bin/python benchmarks/bench_cold_start.py [--sweep FILE] [--jobs 2] [--repeat 2]
       [--json]
Another tree (a before/after comparison): run this file with PYTHONPATH set to that tree; the
sweep runs from the current directory's tree in the child processes with the same PYTHONPATH.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_SWEEP = HERE / "sweep_cold_start.yaml"
TARGET_EXTRA_S = 3.0


def timed_sweep(sweep: Path, jobs: int, cache_dir: Path, out: Path) -> tuple[float, float]:
    """(wall, CPU) time [s] of one `btsmc sweep` in a fresh process with this numba cache."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    cmd = [sys.executable, "-m", "btsmc", "sweep", str(sweep), "--no-plot", "--jobs", str(jobs)]
    cmd += ["--out", str(out)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"sweep exited {done.returncode}: {done.stderr.strip()[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--sweep", type=Path, default=DEFAULT_SWEEP)
    p.add_argument("--jobs", type=int, default=2, help="the batch engine's threads")
    p.add_argument("--repeat", type=int, default=2, help="cold/warm pairs")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()
    sweep = args.sweep.resolve()
    cold: list[tuple[float, float]] = []
    warm: list[tuple[float, float]] = []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            cache = Path(tmp) / "numba-cache"
            cold.append(timed_sweep(sweep, args.jobs, cache, Path(tmp) / "cold"))
            warm.append(timed_sweep(sweep, args.jobs, cache, Path(tmp) / "warm"))
    out: dict[str, object] = {
        "sweep": str(sweep),
        "jobs": args.jobs,
        "target_extra_s": TARGET_EXTRA_S,
    }
    for i, kind in enumerate(("wall", "cpu")):
        c, w = [r[i] for r in cold], [r[i] for r in warm]
        out[f"cold_{kind}_s"] = [round(x, 2) for x in c]
        out[f"warm_{kind}_s"] = [round(x, 2) for x in w]
        out[f"extra_{kind}_s"] = round(
            statistics.median(a - b for a, b in zip(c, w, strict=True)), 2
        )
    if args.json:
        print(json.dumps(out))
        return
    print(f"sweep {sweep.name}, --jobs {args.jobs}, {args.repeat} cold/warm pairs")
    for kind in ("wall", "cpu"):
        cold_s = ", ".join(f"{x:.2f}" for x in out[f"cold_{kind}_s"])  # type: ignore[attr-defined]
        warm_s = ", ".join(f"{x:.2f}" for x in out[f"warm_{kind}_s"])  # type: ignore[attr-defined]
        print(
            f"  {kind:4} [s]  cold (empty NUMBA_CACHE_DIR): {cold_s}   warm (its cache): {warm_s}"
        )
        print(f"  {kind:4} [s]  the first run's extra: {out[f'extra_{kind}_s']:.2f}")
    verdict = "met" if out["extra_wall_s"] <= TARGET_EXTRA_S else "not met"  # type: ignore[operator]
    print(f"  target: extra wall time <= {TARGET_EXTRA_S:.0f} s: {verdict}")


if __name__ == "__main__":
    main()
