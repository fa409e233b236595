"""`btsmc compare FILE`: the analytic model (Eq. 12-13) against MuJoCo rigid-body physics.

Runs the scenario in closed loop on both plants with the same controller and actuation, replays
each run's rotor commands (w_i^2; under ideal actuation, u1..u4) open loop on the other plant,
and reports per channel the largest and RMS difference and when it first passes --threshold.
--effects measures each modelling difference on its own; --amplitudes sweeps the attitude
amplitude of the scenario's sine references. See docs/analytic-vs-mujoco.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from btsmc.cli import common


def add_parser(sub: argparse._SubParsersAction) -> None:
    from btsmc.compare import DEFAULT_LIMIT, DEFAULT_THRESHOLD

    p = sub.add_parser(
        "compare", help="compare the analytic model against MuJoCo", description=__doc__
    )
    p.add_argument("files", nargs=1, metavar="FILE", help="a scenario YAML file")
    common.add_run_options(p, plant=False)
    p.add_argument("--figures", type=Path, metavar="DIR", help="write PNG figures into DIR")
    p.add_argument(
        "--threshold",
        type=_positive,
        default=DEFAULT_THRESHOLD,
        help=f"open-loop |difference| whose first crossing is reported [rad or m] "
        f"(default {DEFAULT_THRESHOLD})",
    )
    p.add_argument(
        "--effects",
        action="store_true",
        help="also measure each difference between Eq. 12-13 and the rigid body on its own",
    )
    p.add_argument(
        "--amplitudes",
        nargs="?",
        const="default",
        metavar="A,B,...",
        help="sweep the attitude sine amplitude [rad] (default list 0.05,0.1,0.2,...,1.0)",
    )
    p.add_argument(
        "--limit",
        type=_positive,
        default=DEFAULT_LIMIT,
        help=f"relative RMSE difference at which the sweep says the models part "
        f"(default {DEFAULT_LIMIT})",
    )
    p.set_defaults(handler=main)


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, not {text!r}")
    return value


# --- the command -------------------------------------------------------------------------------


def main(args: argparse.Namespace) -> int:
    from btsmc.cli import signals
    from btsmc.compare import NoSineReference, parse_amplitudes, with_attitude_amplitude
    from btsmc.scenario import ScenarioError

    (scenario,) = common.load_all(args.files)
    try:  # an override the file's parameters do not suit is bad input, found before any run
        scenario = scenario.with_overrides(None, args.actuation, args.controller)
    except ScenarioError as exc:
        raise common.BadInput([str(exc)]) from None
    if not args.no_log and args.amplitudes is None:
        common.check_log_dir(args.log_dir)
    amplitudes = None
    if args.amplitudes is not None:
        try:
            amplitudes = parse_amplitudes(args.amplitudes)
            with_attitude_amplitude(scenario, amplitudes[0])  # bad input before any physics
        except (ValueError, NoSineReference) as exc:
            raise common.BadInput([str(exc)]) from None
    with signals.handled() as stop:
        if amplitudes is not None:
            status = _sweep(scenario, amplitudes, args, stop)
        else:
            status = _compare_one(scenario, args, stop)
    if stop.requested():
        signals.report(stop)
        return stop.exit_code
    return status


def _compare_one(scenario: Any, args: argparse.Namespace, stop: Any) -> int:
    from btsmc.compare import study
    from btsmc.compare.text import describe

    show = common.show_progress(args.json)
    with common.progress_bar(2 * scenario.n_steps, f"{scenario.name} [compare]", show) as bar:
        comp = study(
            scenario,
            log=not args.no_log,
            log_dir=args.log_dir,
            threshold=args.threshold,
            effects=args.effects,
            figures=args.figures,
            progress=bar,
            should_stop=stop,
            engine=args.engine,
        )
    if comp.stopped:
        for p in comp.logs if comp.stopped == "comparison" else ():
            common.error(f"btsmc: the interrupted comparison's log: {p}")
        return common.EXIT_SIGINT
    if args.json:
        common.emit_json(comp.as_json())
    else:
        print(describe(comp), flush=True)
    if comp.status in ("failed", "lost"):
        for name, r in comp.closed_loop.items():
            if r.status in ("failed", "lost"):
                common.error(f"{scenario.path}: the {name} plant's run {r.status}: {r.message}")
        return common.EXIT_RUN_FAILED
    return common.EXIT_OK


def _sweep(scenario: Any, amplitudes: list[float], args: argparse.Namespace, stop: Any) -> int:
    from btsmc.compare import amplitude_sweep
    from btsmc.compare.text import sweep_row_line, sweep_summary

    def on_row(row: Any) -> None:
        if args.json:
            common.emit_json({"amplitude": row.amplitude, **row.comparison.as_json()})
        else:
            print(sweep_row_line(row), flush=True)

    sweep = amplitude_sweep(
        scenario, amplitudes, args.threshold, args.limit, on_row=on_row, should_stop=stop
    )
    if stop.requested():
        return common.EXIT_SIGINT
    figures = []
    if args.figures is not None:
        from btsmc.compare.figures import sweep_outputs

        figures = sweep_outputs(sweep, args.figures, args.threshold)
    if args.json:
        common.emit_json({**sweep.as_json(), "figures": [str(f) for f in figures]})
    else:
        print(sweep_summary(sweep))
        for f in figures:
            print(f"figure: {f}")
    failed = [r for r in sweep.rows if r.comparison.status in ("failed", "lost")]
    return common.EXIT_RUN_FAILED if failed else common.EXIT_OK
