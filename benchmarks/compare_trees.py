"""Before/after: benchmarks/bench_step.py from two source trees, interleaved.

Steps/s: each path's best run; x bare: the median over the rounds of bench_step.py's ratios.

On a shared machine the load changes from minute to minute; running the two trees in turn,
ROUNDS times, and keeping each path's best run compares them under the same conditions.

Usage (a tree is a directory holding btsmc/ and benchmarks/, e.g. from `git archive REV`):
    .venv/bin/python benchmarks/compare_trees.py ROUNDS BEFORE_TREE AFTER_TREE [bench_step options]
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys


def main() -> None:
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    rounds, trees, extra = int(sys.argv[1]), sys.argv[2:4], sys.argv[4:]
    best: dict[str, dict[str, float]] = {t: {} for t in trees}
    ratios: dict[str, dict[str, list[float]]] = {t: {} for t in trees}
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
            report = json.loads(out.stdout)
            for path, rate in report["steps_per_s"].items():
                best[tree][path] = max(best[tree].get(path, 0.0), rate)
                ratios[tree].setdefault(path, []).append(report["ratio_to_bare"][path])
            ratios[tree].setdefault("on_off", []).append(report["log_on_over_off"])
    print(f"{'path':<14}" + "".join(f"{t[-30:]:>34}" for t in trees))
    for path in best[trees[0]]:
        cells = ""
        for t in trees:
            ratio = statistics.median(ratios[t][path])
            cells += f"{best[t][path]:>18.0f} ({ratio:.3f} x bare)"
        print(f"{path:<14}{cells}")
    for t in trees:
        print(f"log on / off, {t}: {statistics.median(ratios[t]['on_off']):.3f}")
    print(json.dumps({"best_steps_per_s": best, "ratios": ratios}))


if __name__ == "__main__":
    main()
