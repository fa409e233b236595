"""`btsmc bench BENCH.yaml`: judge controllers over held-out Monte Carlo draws.

Every controller of the bench file flies every scenario over the same draws (common random
numbers: draw i is the same vehicle, disturbance and seed for each), on the batch engine by
default (docs/batch.md), the pool, or Dask (`--cluster`). Writes, in `--out DIR` (default
logs/bench/NAME/): NAME_draws.csv (one row per draw), NAME_summary.csv (per scenario x controller
x metric x channel: the mean with its bootstrap BCa interval, the CVaR of the worst 10 %, the
lost rate with its Wilson interval, the paired difference against the baseline with its interval
and a Wilcoxon p-value), the Markdown tables (NAME with the suffix `.md`) and NAME_METRIC.png
(box plots per channel). docs/fair.md describes the file and the numbers.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsmc.cli import common, signals
from btsmc.cli.sweep import add_engine_options, chosen_engine


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench", help="judge controllers over held-out Monte Carlo draws", description=__doc__
    )
    p.add_argument("file", metavar="BENCH", help="bench YAML file (docs/fair.md)")
    add_engine_options(p)
    p.add_argument("--out", type=Path, help="output directory (default: logs/bench/NAME/)")
    p.add_argument("--no-plot", action="store_true", help="write the tables only")
    p.add_argument(
        "--dry-run", action="store_true", help="validate the file, count the draws; fly nothing"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="one JSON object per summary row per line, then one closing object",
    )
    p.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from btsmc.fair.bench import default_out_dir, run_bench, write_outputs
    from btsmc.fair.bench_file import load_bench

    engine = chosen_engine(args)
    bench = load_bench(Path(args.file))  # bad input: InputError, one line, exit 2
    total = bench.planned.total
    if args.dry_run:
        line = {"bench": bench.name, "draws": total, "entrants": [e.name for e in bench.entrants]}
        if args.json:
            common.emit_json(line)
        else:
            print(
                f"{bench.name}: {total} draws ({len(bench.plan.scenarios)} scenarios x "
                f"{len(bench.entrants)} controllers x {bench.spec.samples} samples)"
            )
        return common.EXIT_OK
    out = args.out if args.out is not None else default_out_dir(bench)
    bar = common.count_bar(total, bench.name, "draw", args.json)

    def progress(done: int, _total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)

    notice = common.notice_printer(bar, f"{bench.name}: ")

    try:
        with signals.handled() as stop:
            result = run_bench(
                bench,
                engine=engine,
                cluster=args.cluster,
                jobs=args.jobs,
                progress=progress,
                should_stop=stop,
                notice=notice,
            )
    finally:
        if bar is not None:
            bar.close()
    if stop.requested():  # a partial bench is no judgement: nothing is written
        signals.report(stop, f"{len(result.rows)} of {total} draws had finished; none written")
        return stop.exit_code
    files = write_outputs(result, out, plots=not args.no_plot)
    if args.json:
        for row in result.summary:
            common.emit_json(row)
        common.emit_json(result.final(engine))
    else:
        print((files["markdown"]).read_text(encoding="utf-8"))
        print(
            f"{bench.name}: {len(result.rows)} draws ({result.count('lost')} lost, "
            f"{result.count('failed')} failed) on {engine} in {result.wall_s:.1f} s"
        )
        for kind, path in files.items():
            print(f"{kind.replace('_', ' ')}: {path}")
    for r in result.rows:
        if r.status != "ok":
            common.error(
                f"{args.file}: {r.scenario}, {r.entrant}, draw {r.draw} {r.status}: {r.message}"
            )
    if result.count("error"):
        return common.EXIT_INTERNAL
    return common.EXIT_RUN_FAILED if len(result.rows) != result.count("ok") else common.EXIT_OK
