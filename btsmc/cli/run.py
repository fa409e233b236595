"""`btsmc run FILE...`: run scenario files headless and report per-channel metrics."""

from __future__ import annotations

import argparse

from btsmc.cli import common
from btsmc.runner import run_scenario
from btsmc.sim import RunResult


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run scenario files headless", description=__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario YAML files")
    common.add_run_options(p)
    p.set_defaults(handler=main)


def describe(result: RunResult) -> str:
    """The readable report of one run."""
    head = (
        f"{result.scenario}: plant={result.plant} actuation={result.actuation} "
        f"controller={result.controller} status={result.status} "
        f"steps={result.steps} wall={result.wall_s:.2f} s"
    )
    lines = [
        head,
        common.metrics_table(result.metrics, ("rmse", "max_abs_error", "final_abs_error")),
    ]
    if result.message:
        lines.append(f"failed: {result.message}")
    lines.append(f"log: {result.log}" if result.log else "log: none (--no-log)")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    scenarios = common.load_all(args.files)
    status = common.EXIT_OK
    for scenario in scenarios:
        scenario = scenario.with_overrides(args.plant, args.actuation, args.controller)
        label = f"{scenario.name} [{scenario.plant}/{scenario.controller}]"
        with common.progress_bar(scenario.n_steps, label, common.show_progress(args.json)) as bar:
            result = run_scenario(scenario, args.log_dir, log=not args.no_log, progress=bar)
        if args.json:
            common.emit_json(result.as_json())
        else:
            print(describe(result), flush=True)
            print(flush=True)
        if result.status == "failed":
            common.error(f"{scenario.path}: run failed: {result.message}")
            status = max(status, common.EXIT_RUN_FAILED)
        elif result.status == "interrupted":
            return result.exit_code
    return status
