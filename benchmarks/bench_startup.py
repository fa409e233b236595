"""Where a warm `btsmc run` process's time goes: a short compiled run in a fresh process, timed
span by span (docs/engines.md#start-up).

The child process does what `btsmc run FILE --no-log --engine compiled` does, in its order,
with a perf_counter mark after each step:

  interpreter       python's own start-up (a fresh `python -c pass`, measured apart)
  imports           the modules the `run` command imports (btsmc.cli.main, btsmc.cli.run)
  scenario          load_scenario: the YAML read, pydantic's validation, the resolved scenario
  engine choice     choose_engine: btsmc.batch's import and its cache key, MuJoCo's reach
  rig               build: the MJCF load (MjModel, MjData), the controller, mixer, references
  numba target      numba's CPU target initialised (its typing and lowering registries)
  first run         the compiled run: packing, the kernel's cache load, the physics, metrics
  second run        the same run again in the same process: what the first run's extra was
  exit              from the command's end to the process's end (the interpreter's teardown,
                    or the CLI's quick exit, btsmc/cli/exit.py, where the tree has one)

Run it on another tree to compare: `PYTHONPATH=/other/tree python benchmarks/bench_startup.py`
(steps the tree lacks are timed the old way: numba's own refresh, sys.exit). The numba cache is
warmed first by one run of the file. The machine's load average is printed: on a shared machine
take the median of --repeat processes.

Usage: .venv/bin/python benchmarks/bench_startup.py [--scenario FILE] [--seconds 0.1]
       [--repeat 3] [--json]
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

CHILD = r"""
import sys, time, json
marks = [("start", time.perf_counter())]
def mark(name):
    marks.append((name, time.perf_counter()))
import btsmc.cli.main, btsmc.cli.run
import os
os.environ.setdefault(*getattr(btsmc.cli.main, "HEADLESS_GL", ("BTSMC_UNSET", "")))  # as entry()
mark("imports")
from btsmc.simulation import load_scenario
scenario = load_scenario(sys.argv[1])
mark("scenario")
from btsmc.single import choose_engine
assert choose_engine(scenario, "compiled") == "compiled"
mark("engine choice")
from btsmc.loop import build
rig = build(scenario)
mark("rig")
try:
    from btsmc.batch.numba_target import ready_target
except ImportError:
    from numba.core.registry import cpu_target
    ready_target = cpu_target.target_context.refresh
ready_target()
mark("numba target")
from btsmc.single.fly import fly
fly(rig, (), rerun=lambda: None)
mark("first run")
fly(build(scenario), (), rerun=lambda: None)
mark("second run")
spans = {b[0]: b[1] - a[1] for a, b in zip(marks, marks[1:])}
sys.stdout.write(json.dumps({"spans": spans, "end": time.time()}) + "\n")
sys.stdout.flush()
try:
    from btsmc.cli.exit import leave
except ImportError:
    sys.exit(0)
leave(0, "run")
"""

ORDER = (
    "interpreter",
    "imports",
    "scenario",
    "engine choice",
    "rig",
    "numba target",
    "first run",
    "second run",
    "exit",
)


def _interpreter_s() -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - t0


def one_process(file: Path) -> dict[str, float]:
    """The spans [s] of one fresh process flying `file`, and its whole wall time."""
    interpreter = _interpreter_s()
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(file)], capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - t0
    end = time.time()
    got = json.loads(out.stdout.splitlines()[-1])
    spans = {"interpreter": interpreter, **got["spans"], "exit": end - got["end"]}
    spans["process"] = wall
    spans["unaccounted"] = wall - sum(v for k, v in spans.items() if k != "process")
    return spans


def main() -> None:
    from btsmc.sweep import scenario_with
    from btsmc.vehicle import PROJECT_ROOT

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--scenario", type=Path, default=PROJECT_ROOT / "scenarios" / "paper_step.yaml")
    p.add_argument("--seconds", type=float, default=0.1, help="simulated time of the run [s]")
    p.add_argument("--repeat", type=int, default=3, help="processes (medians are kept)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sc = scenario_with(
            args.scenario, {"plant": "mujoco", "actuation": "rotors", "duration": args.seconds}
        )
        file = Path(tmp) / "run.yaml"
        file.write_text(sc.text, encoding="utf-8")
        cmd = [sys.executable, "-m", "btsmc", "run", str(file), "--no-log", "--engine", "compiled"]
        subprocess.run(cmd, check=True, capture_output=True)  # warm the numba cache
        load = os.getloadavg()
        runs = [one_process(file) for _ in range(args.repeat)]
    keys = [*ORDER, "unaccounted", "process"]
    median = {k: statistics.median(r[k] for r in runs) for k in keys}
    report = {"seconds": args.seconds, "median_s": median, "load_average": load}
    if args.json:
        print(json.dumps(report))
        return
    print(
        f"a {args.seconds:g} s compiled MuJoCo run in a fresh process, medians of "
        f"{args.repeat}, load average {load[0]:.1f}"
    )
    for k in keys:
        print(f"  {k:<14}{1000 * median[k]:9.1f} ms")


if __name__ == "__main__":
    main()
