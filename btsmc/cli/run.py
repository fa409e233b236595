"""`btsmc run FILE...`: run scenario files headless and report per-channel metrics."""

from __future__ import annotations

import argparse

from btsmc.cli import common, signals
from btsmc.runner import run_scenario
from btsmc.scenario import ScenarioError
from btsmc.sim import RunResult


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


def main(args: argparse.Namespace) -> int:
    scenarios = common.load_all(args.files)
    try:  # an override the file's parameters do not suit is bad input too, found before any run
        scenarios = [
            s.with_overrides(args.plant, args.actuation, args.controller) for s in scenarios
        ]
    except ScenarioError as exc:
        raise common.BadInput([str(exc)]) from None
    common.check_log_dir(args.log_dir)
    if getattr(args, "live", False):
        check_live_port(args.live_port)
    status = common.EXIT_OK
    result: RunResult | None = None
    with signals.handled() as stop:
        for scenario in scenarios:
            if stop.requested():
                break  # a signal between runs: start no other run
            label = f"{scenario.name} [{scenario.plant}/{scenario.controller}]"
            show = common.show_progress(args.json)
            with common.progress_bar(scenario.n_steps, label, show) as bar:
                result = run_scenario(
                    scenario,
                    args.log_dir,
                    log=not args.no_log,
                    progress=bar,
                    should_stop=stop,
                    live=getattr(args, "live", False),
                    live_port=getattr(args, "live_port", None),
                )
            if args.json:
                common.emit_json(result.as_json())
            else:
                print(describe(result), flush=True)
                print(flush=True)
            if result.status == "failed":
                common.error(f"{scenario.path}: run failed: {result.message}")
                status = max(status, common.EXIT_RUN_FAILED)
            elif result.status == "lost":  # the flight envelope (btsmc/envelope.py), exit 3
                common.error(f"{scenario.path}: vehicle lost: {result.message}")
                status = max(status, common.EXIT_RUN_FAILED)
            elif result.status == "interrupted":
                break
    if stop.requested():
        signals.report(stop, stopped_where(result))
        return stop.exit_code
    return status
