"""`btsmc tune TUNE.yaml`: tune each listed controller with the same budget of trials on Optuna.

Each controller has its own study `<name>/<controller>` in one storage (an SQLite file
logs/tune/NAME.db by default, `--storage URL` for any database Optuna takes; optuna-dashboard
opens it), and gets exactly `budget.trials` COMPLETE trials, one at a time. Every trial flies the
same Monte Carlo draws of the training scenarios (on the batch engine, on Dask with
`--cluster`). Run the same command again after a kill to resume: trials left running by a dead
process are marked FAIL and run again. Outputs go to `--out DIR` (default: TUNE.yaml's
directory/tuned/): `<controller>.yaml`, the best parameters as a scenario's `controller.params`
takes them, and NAME_convergence.png (docs/tuning.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from btsmc.cli import common, signals
from btsmc.cli.sweep import add_engine_options, chosen_engine


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tune", help="tune controllers with an equal budget (Optuna)", description=__doc__
    )
    p.add_argument("file", metavar="TUNE", help="tune YAML file (docs/tuning.md)")
    p.add_argument(
        "--storage",
        metavar="URL",
        help="the Optuna storage (default: sqlite:///logs/tune/NAME.db of the project)",
    )
    p.add_argument("--out", type=Path, help="output directory (default: TUNE's directory/tuned/)")
    add_engine_options(p)
    p.add_argument(
        "--json",
        action="store_true",
        help="one JSON object per completed trial per line, then one summary object",
    )
    p.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from btsmc.fair.tune import default_out_dir, load_tuning, run_tuning, write_outputs

    engine = chosen_engine(args)
    tuning = load_tuning(Path(args.file))  # bad input: one line, exit 2
    out = args.out if args.out is not None else default_out_dir(tuning.file.path)
    n = len(tuning.file.spec.controllers)
    bar = common.count_bar(tuning.budget * n, tuning.name, "trial", args.json)
    notice = common.notice_printer(bar)

    def on_trial(record: Any) -> None:
        if bar is not None and record.value is not None:
            bar.update(1)
            bar.set_postfix_str(f"{record.controller} best {record.best:.4g}")
        if args.json:
            common.emit_json(
                {
                    "tune": tuning.name,
                    "controller": record.controller,
                    "trial": record.k,
                    "number": record.number,
                    "value": record.value,
                    "best": record.best,
                    "lost": record.lost,
                    "draws": record.draws,
                    "refused": record.refused,
                    "params": record.params,
                }
            )

    with signals.handled() as stop:
        try:
            result = run_tuning(
                tuning,
                storage=args.storage,
                engine=engine,
                cluster=args.cluster,
                jobs=args.jobs,
                on_trial=on_trial,
                should_stop=stop,
                notice=notice,
            )
        finally:
            if bar is not None:
                bar.close()
    result = write_outputs(tuning, result, out)
    summary = {
        "tune": result.name,
        "storage": result.storage,
        "budget": result.budget,
        "draws_per_trial": result.draws,
        "ran": result.ran,
        "complete": result.complete,
        "wall_s": result.wall_s,
        "figure": str(result.figure) if result.figure else None,
        "failed_stale": result.failed_stale,
        "controllers": {
            c.controller: {
                "study": c.study,
                "trials": c.trials,
                "best_value": c.best_value,
                "best_trial": c.best_trial,
                "best_number": c.best_number,
                "lost": c.lost,
                "refused": c.refused,
                "params": c.params,
                "fragment": str(c.fragment) if c.fragment else None,
            }
            for c in result.controllers
        },
    }
    if args.json:
        common.emit_json(summary)
    else:
        print(
            f"{result.name}: {result.ran} trials run in {result.wall_s:.1f} s; "
            f"storage {result.storage}"
        )
        for c in result.controllers:
            lost = f", {c.lost} of {result.draws} draws lost" if c.lost else ""
            best = f"{c.best_value:.6g} (trial {c.best_trial})" if c.best_value is not None else "-"
            refused = f", {c.refused} proposals refused (not counted)" if c.refused else ""
            print(
                f"  {c.controller}: {c.trials}/{result.budget} trials, best {best}{lost}{refused}"
            )
            if c.fragment:
                print(f"    params: {c.fragment}")
        print(f"figure: {result.figure}")
    if stop.requested():
        signals.report(stop, f"run the same command again to resume ({result.storage})")
        return stop.exit_code
    return common.EXIT_OK
