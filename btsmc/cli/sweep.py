"""`btsmc sweep SWEEP.yaml`: run a Monte Carlo sweep in parallel, write its table and box plots.

The same sweep file runs batched (the default: many cases stepped together on `--jobs N` threads,
docs/batch.md), on the local process pool (`--engine pool`, all cores by default) or on Dask
distributed (`--engine dask` starts a LocalCluster on 127.0.0.1), and gives the same table.
`--cluster ADDRESS` uses an existing scheduler: the batch engine, still the default, sends it one
task per batch; `--engine dask --cluster ADDRESS` one task per case. Outputs go to `--out DIR` (default
logs/sweeps/NAME/): NAME.csv, one row per case sorted by case id, NAME_rmse.png (box plots) and,
for each swept parameter with numeric values, NAME_rmse_vs_PARAMETER.png; with --mcap,
one MCAP log per case under --log-dir (default DIR/mcap). Every finished case is written at once
to DIR/results.jsonl; `--resume` runs only the cases missing there.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from btsmc.cli import common, signals


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a Monte Carlo sweep in parallel", description=__doc__)
    p.add_argument("file", metavar="SWEEP", help="sweep YAML file (README: Sweep files)")
    add_engine_options(p)
    p.add_argument("--out", type=Path, help="output directory (default: logs/sweeps/NAME/)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="run only the cases missing from OUT/results.jsonl (an interrupted run of the "
        "same sweep), then write the whole table",
    )
    p.add_argument("--mcap", action="store_true", help="write one MCAP log per case")
    p.add_argument(
        "--log-dir",
        type=Path,
        help="write per-case MCAP logs here (implies --mcap; default OUT/mcap)",
    )
    p.add_argument("--no-plot", action="store_true", help="write the table only")
    p.add_argument(
        "--dry-run", action="store_true", help="validate the file and list its cases; run nothing"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="one JSON object per case per line, then one summary object",
    )
    p.set_defaults(handler=main)


def add_engine_options(p: argparse.ArgumentParser) -> None:
    """--jobs, --engine and --cluster: where a command's cases fly (sweep, bench)."""
    p.add_argument(
        "--jobs", "-j", type=int, default=None, help="worker processes (default: all cores)"
    )
    p.add_argument(
        "--engine",
        default=None,
        metavar="ENGINE",
        help="batch (the default): cases stepped together in batches on --jobs threads, the "
        "others on the pool (docs/batch.md); pool: local process pool; dask: Dask distributed "
        "(a LocalCluster of --jobs workers on 127.0.0.1, or --cluster)",
    )
    p.add_argument(
        "--cluster",
        metavar="ADDRESS",
        help="run on an existing Dask scheduler, e.g. tcp://10.0.0.5:8786: the batch engine "
        "sends it one task per batch; --engine dask sends one task per case",
    )


def chosen_engine(args: argparse.Namespace) -> str:
    """The engine `add_engine_options`' flags ask for (default batch); BadInput when they do
    not make sense."""
    from btsmc.sweep import engine_names

    if args.jobs is not None and args.jobs < 1:
        raise common.BadInput([f"--jobs: must be >= 1, not {args.jobs}"])
    engine = args.engine or "batch"  # --cluster moves the batch engine onto the cluster
    if engine not in engine_names():
        raise common.BadInput(
            [f"--engine: unknown engine {engine!r} (expected one of: {', '.join(engine_names())})"]
        )
    if engine == "pool" and args.cluster:
        raise common.BadInput(["--cluster: runs on Dask, not with --engine pool"])
    return engine


def main(args: argparse.Namespace) -> int:
    from btsmc.sweep import (
        Results,
        default_out_dir,
        load_sweep,
        plot_rmse,
        plot_rmse_against,
        run_sweep,
        write_table,
    )

    engine = chosen_engine(args)
    sweep = load_sweep(Path(args.file))  # bad input: InputError, one line, exit 2
    if args.dry_run:
        return _dry_run(sweep, args.json)
    out = args.out if args.out is not None else default_out_dir(sweep)
    mcap_dir = (args.log_dir or out / "mcap") if args.mcap or args.log_dir else None
    results = Results(out)
    done = results.start(sweep, resume=args.resume)  # ResumeError: another sweep's results
    if args.resume:
        common.error(
            f"{sweep.name}: resuming: {len(done)} of {len(sweep.tasks)} cases already in "
            f"{results.path}, running {len(sweep.tasks) - len(done)}"
        )
    bar = common.count_bar(len(sweep.tasks), sweep.name, "case", args.json, initial=len(done))
    notice = common.notice_printer(bar, f"{sweep.name}: ")

    def on_row(row: dict[str, Any]) -> None:
        if bar is not None:
            bar.update(1)
        if args.json:
            common.emit_json(row["_json"])

    try:
        with signals.handled() as stop:
            result = run_sweep(
                sweep,
                args.jobs,
                engine,
                args.cluster,
                mcap_dir,
                on_row,
                stop,
                results=results,
                done=done,
                notice=notice,
            )
    finally:
        results.close()
        if bar is not None:
            bar.close()
    write_table(result, out / f"{sweep.name}.csv")
    if not args.no_plot:
        plot_rmse(result, out / f"{sweep.name}_rmse.png")
        plot_rmse_against(result, sweep.keys, out)
    summary = result.summary()
    if args.json:
        common.emit_json(summary)
    else:
        resumed = f", {summary['resumed']} resumed" if summary["resumed"] else ""
        lost = f", {summary['lost']} lost" if summary["lost"] else ""
        print(
            f"{sweep.name}: {summary['cases']} cases ({summary['failed']} failed{lost}{resumed}) on "
            f"{summary['engine']} with {summary['workers']} workers in {summary['wall_s']:.2f} s: "
            f"{summary['cases_per_min']:.1f} cases/min, {summary['steps_per_s']:.0f} steps/s",
            flush=True,
        )
        print(f"table: {summary['table']}")
        for plot in [summary["plot"], *summary["parameter_plots"]]:
            if plot:
                print(f"plot: {plot}")
    if result.retried:
        shown = ", ".join(f"{c} ({n}x)" for c, n in sorted(result.retried.items()))
        common.error(f"{args.file}: re-ran after their worker died: case {shown}")
    for row in result.rows:
        if row["status"] != "ok":
            common.error(f"{args.file}: case {row['case']} {row['status']}: {row['message']}")
    if stop.requested():  # the finished cases are in the table and in results.jsonl
        signals.report(stop, f"the other cases run with --resume --out {out}")
        return stop.exit_code
    if any(row["status"] == "error" for row in result.rows):
        return common.EXIT_INTERNAL
    return common.EXIT_RUN_FAILED if result.failed else common.EXIT_OK


def _dry_run(sweep: Any, json_mode: bool) -> int:
    if json_mode:
        for t in sweep.tasks:
            common.emit_json({"case": t.case, "params": t.values})
        common.emit_json(
            {"sweep": sweep.name, "cases": len(sweep.tasks), "steps": sweep.total_steps}
        )
        return common.EXIT_OK
    print(f"{sweep.name}: {len(sweep.tasks)} cases, {sweep.total_steps} physics steps in all")
    for t in sweep.tasks[:20]:
        print(f"  case {t.case}: " + ", ".join(f"{k}={v!r}" for k, v in t.values.items()))
    if len(sweep.tasks) > 20:
        print(f"  ... and {len(sweep.tasks) - 20} more")
    return common.EXIT_OK
