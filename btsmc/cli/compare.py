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

from btsmc import CHANNELS
from btsmc.cli import common


def add_parser(sub: argparse._SubParsersAction) -> None:
    from btsmc.amplitude_sweep import DEFAULT_LIMIT
    from btsmc.compare import DEFAULT_THRESHOLD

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


def parse_amplitudes(text: str) -> list[float]:
    """'0.05,0.1,...' -> [0.05, 0.1, ...]; 'default' -> the default list; BadInput otherwise."""
    from btsmc.amplitude_sweep import DEFAULT_AMPLITUDES

    if text == "default":
        return list(DEFAULT_AMPLITUDES)
    out = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            raise common.BadInput(
                [f"--amplitudes: {part!r} is not a number (expected e.g. 0.05,0.1,0.5)"]
            ) from None
        if not 0.0 < value < float("inf"):
            raise common.BadInput([f"--amplitudes: {part!r} must be a positive amplitude [rad]"])
        out.append(value)
    return out


# --- readable output ---------------------------------------------------------------------------


def closed_loop_table(comp: Any) -> str:
    a, m = comp.closed_loop["analytic"].metrics, comp.closed_loop["mujoco"].metrics
    rel = comp.rmse_relative_difference()
    head = (
        f"{'channel':<8}{'rmse analytic':>15}{'rmse mujoco':>15}{'rel. diff':>11}"
        f"{'max|e| analytic':>17}{'max|e| mujoco':>15}"
    )
    rows = [head]
    for c in CHANNELS:
        rows.append(
            f"{c:<8}{a['rmse'][c]:>15.6g}{m['rmse'][c]:>15.6g}{100 * rel[c]:>10.1f}%"
            f"{a['max_abs_error'][c]:>17.6g}{m['max_abs_error'][c]:>15.6g}"
        )
    return "\n".join(rows)


def divergence_table(div: dict[str, dict[str, float | None]]) -> str:
    rows = [f"{'channel':<8}{'max |diff|':>14}{'rms diff':>14}{'first > thr [s]':>17}"]
    for c, d in div.items():
        te = d["t_exceed"]
        rows.append(
            f"{c:<8}{d['max_abs']:>14.6g}{d['rms']:>14.6g}"
            f"{(f'{te:.4f}' if te is not None else 'never'):>17}"
        )
    return "\n".join(rows)


def describe(comp: Any) -> str:
    s = comp.scenario
    lines = [
        f"{s.name}: analytic vs mujoco, controller={s.controller} actuation={s.actuation} "
        f"status={comp.status} wall={comp.wall_s:.2f} s",
        "",
        "closed loop (same controller and actuation on both plants):",
        closed_loop_table(comp),
    ]
    for target, o in comp.open_loop.items():
        lines += [
            "",
            f"open loop: {o.source}'s {'u1..u4' if o.replayed == 'u' else 'w_i^2'} replayed "
            f"on {target} (threshold {o.threshold:g}; status {o.status}"
            f"{': ' + o.message if o.message else ''}):",
            divergence_table(o.divergence()),
        ]
    for name, r in comp.closed_loop.items():
        if r.message:
            lines.append(f"{name} closed loop failed: {r.message}")
    effects = comp.extra.get("effects")
    if effects:
        lines += ["", "effects, one at a time (open loop, mujoco's commands; max |diff|):"]
        chans = ("phi", "theta", "psi", "z", "x", "y")
        lines.append(f"{'effect':<13}" + "".join(f"{c:>11}" for c in chans))
        for key, e in effects.items():
            lines.append(
                f"{key:<13}" + "".join(f"{e['divergence'][c]['max_abs']:>11.3g}" for c in chans)
            )
    limits = comp.extra.get("rotor_limits")
    if limits:
        lines += ["", "rotor limits (closed loop, rotors vs ideal actuation):"]
        for name, r in limits.items():
            rr = ", ".join(f"{c} {r['rmse_rotors'][c]:.4g}" for c in CHANNELS)
            ri = ", ".join(f"{c} {r['rmse_ideal'][c]:.4g}" for c in CHANNELS)
            lines.append(
                f"  {name}: saturated {100 * r['saturation_share_rotors']:.1f} % of samples; "
                f"RMSE rotors [{rr}] ideal [{ri}]"
            )
    spin = comp.extra.get("rotor_spin_closed_loop")
    if spin:
        rel = spin["rmse_relative_difference_at_rest"]
        lines += [
            "",
            "closed loop on mujoco with the rotors at rest (no gyroscopic, no spin-up torque): "
            "relative RMSE difference to analytic "
            + ", ".join(
                f"{c} {100 * rel[c]:.1f} %" if rel[c] is not None else f"{c} inf" for c in CHANNELS
            ),
        ]
    if comp.logs:
        lines += ["", *(f"log: {p}" for p in comp.logs)]
    else:
        lines += ["", "log: none (--no-log)"]
    figures = comp.extra.get("figures")
    if figures:
        lines += [f"figure: {f}" for f in figures]
    return "\n".join(lines)


# --- the command -------------------------------------------------------------------------------


def main(args: argparse.Namespace) -> int:
    from btsmc.amplitude_sweep import NoSineReference, with_attitude_amplitude
    from btsmc.cli import signals
    from btsmc.scenario import ScenarioError

    (scenario,) = common.load_all(args.files)
    try:  # an override the file's parameters do not suit is bad input, found before any run
        scenario = scenario.with_overrides(None, args.actuation, args.controller)
    except ScenarioError as exc:
        raise common.BadInput([str(exc)]) from None
    if not args.no_log and args.amplitudes is None:
        common.check_log_dir(args.log_dir)
    amplitudes = parse_amplitudes(args.amplitudes) if args.amplitudes is not None else None
    if amplitudes is not None:
        try:
            with_attitude_amplitude(scenario, amplitudes[0])  # bad input before any physics
        except NoSineReference as exc:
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
    from btsmc.compare import compare, measure_effects, rotor_limits, rotor_spin_closed_loop
    from btsmc.compare_logs import CompareLog

    log = None if args.no_log else CompareLog(scenario, args.log_dir)
    label = f"{scenario.name} [compare]"
    try:
        show = common.show_progress(args.json)
        with common.progress_bar(2 * scenario.n_steps, label, show) as bar:
            progress = _two_runs(bar, scenario.n_steps) if bar is not None else None
            comp = compare(
                scenario,
                log_recorders=log.recorders if log is not None else None,
                threshold=args.threshold,
                progress=progress,
                should_stop=stop,
            )
    finally:
        if log is not None:
            log.close()
    if log is not None:
        comp.logs = log.paths()
        comp.log = comp.logs[0] if comp.logs else None
    if stop.requested() or comp.status == "interrupted":
        for p in comp.logs:
            common.error(f"btsmc: the interrupted comparison's log: {p}")
        return common.EXIT_SIGINT
    if args.effects:
        omega_sq = comp.recordings["mujoco"].omega_sq
        results = measure_effects(scenario, omega_sq, args.threshold, should_stop=stop)
        comp.extra["effects"] = {r.effect.key: r.as_json() for r in results}
        comp.extra["rotor_limits"] = rotor_limits(comp, stop)
        comp.extra["rotor_spin_closed_loop"] = rotor_spin_closed_loop(comp, stop)
        if stop.requested():
            return common.EXIT_SIGINT
    else:
        results = []
    if args.figures is not None:
        from btsmc import compare_figures as cf

        paths = [
            cf.open_loop_figure(comp, args.figures),
            cf.closed_loop_figure(comp, args.figures),
            cf.xy_figure(comp, args.figures),
        ]
        paths += [cf.effect_figure(r, scenario.name, args.figures) for r in results]
        comp.extra["figures"] = [str(p) for p in paths]
    if args.json:
        common.emit_json(comp.as_json())
    else:
        print(describe(comp), flush=True)
    if comp.status == "failed":
        for name, r in comp.closed_loop.items():
            if r.status == "failed":
                common.error(f"{scenario.path}: {name} run failed: {r.message}")
        return common.EXIT_RUN_FAILED
    if comp.status == "interrupted":
        return common.EXIT_SIGINT
    return common.EXIT_OK


def _two_runs(bar: Any, n_steps: int) -> Any:
    """One bar over both closed-loop runs: the second run's counts follow the first's."""
    state = {"offset": 0, "last": 0}

    def update(done: int) -> None:
        if done < state["last"]:
            state["offset"] += state["last"]
        state["last"] = done
        bar(min(state["offset"] + done, 2 * n_steps))

    return update


def _sweep(scenario: Any, amplitudes: list[float], args: argparse.Namespace, stop: Any) -> int:
    from btsmc.amplitude_sweep import amplitude_sweep

    def on_row(row: Any) -> None:
        comp = row.comparison
        if args.json:
            common.emit_json({"amplitude": row.amplitude, **comp.as_json()})
        else:
            rel = comp.rmse_relative_difference()
            print(
                f"A = {row.amplitude:g} rad: status={comp.status}; relative RMSE difference "
                + ", ".join(f"{c} {100 * rel[c]:.1f} %" for c in CHANNELS),
                flush=True,
            )

    sweep = amplitude_sweep(
        scenario, amplitudes, args.threshold, args.limit, on_row=on_row, should_stop=stop
    )
    if stop.requested():
        return common.EXIT_SIGINT
    figures = []
    if args.figures is not None:
        from btsmc import compare_figures as cf

        rmse, rel, ol = sweep.arrays()
        figures.append(
            cf.sweep_figure(
                scenario.name, amplitudes, rmse, rel, ol, args.figures, args.limit, args.threshold
            )
        )
        table_path = args.figures / f"compare-{scenario.name}-amplitude-sweep.md"
        table_path.write_text(sweep.table() + "\n", encoding="utf-8")
        figures.append(table_path)
    first = sweep.first_divergent_amplitude()
    if args.json:
        common.emit_json({**sweep.as_json(), "figures": [str(f) for f in figures]})
    else:
        print()
        print(sweep.table())
        print()
        print(
            f"first amplitude with a closed-loop RMSE difference >= {100 * args.limit:.0f} %: "
            + (f"{first:g} rad" if first is not None else "none in the sweep")
        )
        by_channel = ", ".join(
            f"{c} {a:g}" if a is not None else f"{c} none"
            for c, a in sweep.as_json()["first_divergent_amplitude_by_channel"].items()
        )
        print(f"per channel [rad]: {by_channel}")
        for f in figures:
            print(f"figure: {f}")
    failed = [r for r in sweep.rows if r.comparison.status == "failed"]
    return common.EXIT_RUN_FAILED if failed else common.EXIT_OK
