"""`btsmc paper`: the paper's four experiments with PID, SMC and BTSMC, and Tables 2-3 beside
the paper's values (ours [paper, ours/paper] in every cell), then the further metrics.

The bundled scenarios (scenarios/paper_*.yaml) carry the paper's own setting, the analytic
model with ideal actuation; --plant and --actuation override it. Each of the 12 runs writes its
MCAP log under --log-dir. With --json: one line per run, in the `btsmc run --json` form.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsmc.cli import common, signals
from btsmc.paper import CONTROLLER_ORDER, PaperRun, report, run_paper
from btsmc.registry import PLANTS
from btsmc.scenario import ScenarioError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's Tables 2-3 and Figs 2-11", description=__doc__
    )
    p.add_argument("--plant", choices=PLANTS.names(), help="override the files' plant")
    p.add_argument("--actuation", choices=("rotors", "ideal"), help="override the files' actuation")
    p.add_argument(
        "--log-dir",
        type=Path,
        help="where the MCAP logs go (default: the scenarios' log.dir, else logs/)",
    )
    p.add_argument("--no-log", action="store_true", help="write no MCAP logs")
    p.add_argument("--json", action="store_true", help="one JSON object per run per line")
    p.add_argument(
        "--figures", type=Path, metavar="DIR", help="write the figures (PNG) to this directory"
    )
    p.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help="shorten every run to S seconds (a quick look; the tables need the default 20 s)",
    )
    p.add_argument(
        "--timestep",
        type=float,
        metavar="S",
        help="another physics and control step [s] (a quick look; the default is 1e-4 s)",
    )
    p.add_argument(
        "--controller-extra",
        action="append",
        default=[],
        type=common.controller_type,
        metavar="TYPE",
        help="also fly a user controller (an entry point or package.module:ClassName) in every "
        "experiment and add it to the tables; repeatable",
    )
    common.add_engine_option(p)
    p.set_defaults(handler=main)


def _check(args: argparse.Namespace) -> None:
    problems = []
    for name in ("duration", "timestep"):
        value = getattr(args, name)
        if value is not None and not (value > 0.0 and value < float("inf")):
            problems.append(f"btsmc paper: --{name}: must be a positive number, not {value}")
    if args.duration and args.timestep and args.timestep > args.duration:
        problems.append(
            f"btsmc paper: --timestep: {args.timestep} s is longer than the run ({args.duration} s)"
        )
    if args.figures is not None and args.figures.exists() and not args.figures.is_dir():
        problems.append(f"btsmc paper: --figures: {args.figures} is not a directory")
    if problems:
        raise common.BadInput(problems)


def main(args: argparse.Namespace) -> int:
    _check(args)
    show = common.show_progress(args.json)
    failed: list[PaperRun] = []

    def progress(scenario):  # type: ignore[no-untyped-def]
        label = f"{scenario.name} [{scenario.plant}/{scenario.controller}]"
        return common.progress_bar(scenario.n_steps, label, show)

    def on_run(run: PaperRun) -> None:
        if args.json:
            common.emit_json(run.result.as_json())
        if run.result.status in ("failed", "lost"):  # a lost vehicle is exit 3 too
            failed.append(run)
            what = "vehicle lost" if run.result.status == "lost" else "run failed"
            common.error(
                f"{run.scenario.path}: {what} ({run.controller} on {run.scenario.plant}/"
                f"{run.scenario.actuation}): {run.result.message}"
            )

    common.check_log_dir(args.log_dir)
    try:
        with signals.handled() as stop:
            runs = run_paper(
                plant=args.plant,
                actuation=args.actuation,
                log_dir=args.log_dir,
                log=not args.no_log,
                figures_dir=args.figures,
                duration_s=args.duration,
                timestep_s=args.timestep,
                on_run=on_run,
                progress=progress,
                should_stop=stop,
                controllers=(*CONTROLLER_ORDER, *args.controller_extra),
                engine=args.engine,
            )
    except ScenarioError as exc:
        raise common.BadInput([str(exc)]) from None
    if stop.requested():
        last = runs[-1] if runs else None
        where = f" during {last.experiment}/{last.controller}" if last is not None else ""
        signals.report(stop, f"{len(runs)} run(s) logged{where}")
        return stop.exit_code
    if not args.json:
        print(report(runs), flush=True)
        if args.figures is not None:
            print(f"\nfigures: {args.figures}/", flush=True)
    return common.EXIT_RUN_FAILED if failed else common.EXIT_OK
