"""Before/after: benchmarks/bench_step.py from two source trees, interleaved, best per path.

On a shared machine the load changes from minute to minute; running the two trees in turn,
ROUNDS times, and keeping each path's best run compares them under the same conditions.

Usage (a tree is a directory holding btsmc/ and benchmarks/, e.g. from `git archive REV`):
    .venv/bin/python benchmarks/compare_trees.py ROUNDS BEFORE_TREE AFTER_TREE [bench_step options]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys


def main() -> None:
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    rounds, trees, extra = int(sys.argv[1]), sys.argv[2:4], sys.argv[4:]
    best: dict[str, dict[str, float]] = {t: {} for t in trees}
    for _ in range(rounds):
        for tree in trees:
            out = subprocess.run(
                [
                    sys.executable,
                    f"{tree}/benchmarks/bench_step.py",
                    "--no-memory",
                    "--json",
                    *extra,
                ],
                env={**os.environ, "PYTHONPATH": tree},
                capture_output=True,
                text=True,
                check=True,
            )
            for path, rate in json.loads(out.stdout)["steps_per_s"].items():
                best[tree][path] = max(best[tree].get(path, 0.0), rate)
    print(f"{'path':<14}" + "".join(f"{t[-30:]:>34}" for t in trees))
    for path in best[trees[0]]:
        cells = ""
        for t in trees:
            rate = best[t][path]
            cells += f"{rate:>18.0f} ({rate / best[t]['bare']:.3f} x bare)"
        print(f"{path:<14}{cells}")
    for t in trees:
        b = best[t]
        if b.get("mujoco_mcap"):
            print(f"log on / off, {t}: {b['mujoco_mcap'] / b['mujoco']:.3f}")
    print(json.dumps(best))


if __name__ == "__main__":
    main()
