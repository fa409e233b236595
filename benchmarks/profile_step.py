"""Where a step's time goes: one logged closed-loop run to profile with py-spy, and a summary.

    py-spy record -r 1000 -f raw -o /tmp/step.txt -- \\
        .venv/bin/python benchmarks/profile_step.py --seconds 10
    .venv/bin/python benchmarks/profile_step.py --summarize /tmp/step.txt

The run is scenarios/paper_step.yaml (BTSMC) on MuJoCo with full MCAP logging to a temporary
directory, after a short untimed warm-up. The summary counts py-spy's samples inside
`simulate` by the innermost btsmc function on the stack, so time spent in native code (MuJoCo's
mj_step, the compiled BTSMC law, the Foxglove SDK) is charged to the btsmc function that called
it; the share of each is of all samples in the loop.
"""

from __future__ import annotations

import argparse
import collections
import re
import tempfile
import time
from pathlib import Path

from btsmc.simulation import simulate
from btsmc.sweep import scenario_with
from btsmc.vehicle import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
_LINE = re.compile(r":\d+\)$")


def run(seconds: float, plant: str, log: bool) -> None:
    simulate(scenario_with(SCENARIO, {"duration": 0.05, "plant": plant}))
    scenario = scenario_with(SCENARIO, {"duration": seconds, "plant": plant})
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = simulate(scenario, log=Path(tmp) if log else None)
        wall = time.perf_counter() - t0
    print(f"{result.steps} steps in {wall:.2f} s: {result.steps / wall:.0f} steps/s")


def summarize(path: Path, top: int) -> None:
    """Share of the loop's samples per innermost btsmc function (py-spy's raw format)."""
    shares: collections.Counter[str] = collections.Counter()
    total = 0
    for line in path.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        if not stack:
            continue
        frames = stack.split(";")
        start = next((i for i, f in enumerate(frames) if f.startswith("simulate (")), None)
        if start is None:
            continue
        inner = [f for f in frames[start:] if "btsmc/" in f]
        name = _LINE.sub(")", inner[-1] if inner else frames[start])
        shares[name] += int(count)
        total += int(count)
    print(f"{total} samples inside simulate()")
    for name, count in shares.most_common(top):
        print(f"{100.0 * count / total:5.1f} %  {name}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    p.add_argument("--plant", choices=("mujoco", "analytic"), default="mujoco")
    p.add_argument("--no-log", action="store_true", help="fly without the MCAP log")
    p.add_argument("--summarize", type=Path, help="a py-spy raw profile to summarize")
    p.add_argument("--top", type=int, default=15)
    args = p.parse_args()
    if args.summarize is not None:
        summarize(args.summarize, args.top)
    else:
        run(args.seconds, args.plant, not args.no_log)


if __name__ == "__main__":
    main()
