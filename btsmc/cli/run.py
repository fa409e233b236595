"""`btsmc run FILE...`: run scenario files headless and report per-channel metrics.

Every file is run in turn, whatever became of the one before: a file that is bad input (one
line, exit 2), a run that fails or is lost (exit 3) or a bug in btsmc (exit 1) is reported and
the next file runs. The exit status is the worst of the files' (`common.worst`: 1, then 2, then
3, then 0); a signal ends the command at once with 130 or 143.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from btsmc.cli import common, signals
from btsmc.errors import InputError, RunError
from btsmc.loop import RunResult
from btsmc.scenario import Scenario, ScenarioError, load_scenario
from btsmc.simulation import simulate


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run scenario files headless", description=__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario YAML files")
    common.add_run_options(p)
    p.add_argument(
        "--live",
        action="store_true",
        help="also serve the run to Foxglove (ws://localhost:8765), paced to real time",
    )
    p.add_argument(
        "--live-port", type=int, default=8765, metavar="PORT", help="the --live port on 127.0.0.1"
    )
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
    if "position_rmse" in result.metrics:  # a run that flies a position path
        from btsmc.position.metrics import position_table

        lines.append(position_table(result.metrics))
    if result.message:
        lines.append(f"{result.status}: {result.message}")
    if result.log:  # the path alone on its line (scripts read it), then the size
        lines += [f"log: {result.log}", f"log size: {common.file_size(result.log)}"]
    else:
        lines.append("log: none (--no-log)")
    return "\n".join(lines)


def stopped_where(result: RunResult | None) -> str:
    """Where a signal stopped a multi-run command, for its one line on stderr."""
    if result is None:
        return "before the first run"
    if result.status == "interrupted":
        log = f"; its log is closed: {result.log}" if result.log else ""
        return f"{result.scenario} stopped after {result.steps} steps{log}"
    return f"after {result.scenario}; no further run started"


def check_live_port(port: int) -> None:
    """--live needs a free TCP port on 127.0.0.1: else bad input, before any run or log."""
    import socket

    if not 1 <= port <= 65535:
        raise common.BadInput([f"btsmc run: --live-port: {port} is not a TCP port (1 to 65535)"])
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as exc:
            raise common.BadInput(
                [f"btsmc run: --live-port: cannot serve on 127.0.0.1:{port} ({exc.strerror})"]
            ) from None


def _scenario(path: str, args: argparse.Namespace) -> Scenario:
    """The file's scenario with the command line's overrides; ScenarioError if it is bad."""
    return load_scenario(Path(path)).with_overrides(args.plant, args.actuation, args.controller)


def main(args: argparse.Namespace) -> int:
    common.check_log_dir(args.log_dir)
    if getattr(args, "live", False):
        check_live_port(args.live_port)
    status = common.EXIT_OK
    result: RunResult | None = None
    with signals.handled() as stop:
        for path in args.files:
            if stop.requested():
                break  # a signal between runs: start no other run
            try:
                scenario = _scenario(path, args)
            except ScenarioError as exc:  # bad input: one line, then the next file
                common.error(str(exc))
                status = common.worst(status, common.EXIT_BAD_INPUT)
                continue
            label = f"{scenario.name} [{scenario.plant}/{scenario.controller}]"
            show = common.show_progress(args.json)
            try:
                with common.progress_bar(scenario.n_steps, label, show) as bar:
                    result = simulate(
                        scenario,
                        log=None if args.no_log else (args.log_dir or True),
                        progress=bar,
                        should_stop=stop,
                        live=getattr(args, "live", False),
                        live_port=getattr(args, "live_port", None),
                        engine=args.engine,
                    )
            except InputError as exc:  # found only once the run starts: bad input all the same
                common.error(str(exc))
                status = common.worst(status, common.EXIT_BAD_INPUT)
                continue
            except RunError as exc:
                common.error(str(exc))
                status = common.worst(status, common.EXIT_RUN_FAILED)
                continue
            except Exception as exc:  # a bug in btsmc: one line, then the next file
                if os.environ.get("BTSMC_DEBUG"):
                    raise
                common.error(common.internal_error_line(exc))
                status = common.worst(status, common.EXIT_INTERNAL)
                continue
            if args.json:
                common.emit_json(result.as_json())
            else:
                print(describe(result), flush=True)
                print(flush=True)
            if result.status == "failed":
                common.error(f"{scenario.path}: run failed: {result.message}")
                status = common.worst(status, common.EXIT_RUN_FAILED)
            elif result.status == "lost":  # the flight envelope (btsmc/envelope.py), exit 3
                common.error(f"{scenario.path}: vehicle lost: {result.message}")
                status = common.worst(status, common.EXIT_RUN_FAILED)
            elif result.status == "interrupted":
                break
    if stop.requested():
        signals.report(stop, stopped_where(result))
        return stop.exit_code
    return status
