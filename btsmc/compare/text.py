"""The readable report of `btsmc compare` (without --json): tables of one comparison, the sweep."""

from __future__ import annotations

from btsmc import CHANNELS
from btsmc.compare.amplitude import Sweep, SweepRow
from btsmc.compare.core import DIVERGENCE_CHANNELS, Comparison
from btsmc.units import OUTPUT_UNITS as UNITS


def closed_loop_table(comp: Comparison) -> str:
    """Per channel: both plants' RMSE, their relative difference, both largest |error|."""
    a, m = comp.closed_loop["analytic"].metrics, comp.closed_loop["mujoco"].metrics
    rel = comp.rmse_relative_difference()
    head = (
        f"{'channel':<8}{'unit':<6}{'rmse analytic':>15}{'rmse mujoco':>15}{'rel. diff':>11}"
        f"{'max|e| analytic':>17}{'max|e| mujoco':>15}"
    )
    rows = [head]
    for c in CHANNELS:
        rows.append(
            f"{c:<8}{UNITS[c]:<6}{a['rmse'][c]:>15.6g}{m['rmse'][c]:>15.6g}{100 * rel[c]:>10.1f}%"
            f"{a['max_abs_error'][c]:>17.6g}{m['max_abs_error'][c]:>15.6g}"
        )
    return "\n".join(rows)


def divergence_table(div: dict[str, dict[str, float | None]]) -> str:
    """Per channel: the largest and the RMS difference, the first time past the threshold."""
    rows = [f"{'channel':<8}{'unit':<6}{'max |diff|':>14}{'rms diff':>14}{'first > thr [s]':>17}"]
    for c, d in div.items():
        te = d["t_exceed"]
        rows.append(
            f"{c:<8}{UNITS[c]:<6}{d['max_abs']:>14.6g}{d['rms']:>14.6g}"
            f"{(f'{te:.4f}' if te is not None else 'never'):>17}"
        )
    return "\n".join(rows)


def describe(comp: Comparison) -> str:
    """The whole report of one comparison, with its effects, logs and figures if it has them."""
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
            lines.append(f"{name} closed loop {r.status}: {r.message}")
    lines += _effects(comp)
    if comp.logs:
        lines += ["", *(f"log: {p}" for p in comp.logs)]
    else:
        lines += ["", "log: none (--no-log)"]
    figures = comp.extra.get("figures")
    if figures:
        lines += [f"figure: {f}" for f in figures]
    return "\n".join(lines)


def _effects(comp: Comparison) -> list[str]:
    lines: list[str] = []
    effects = comp.extra.get("effects")
    if effects:
        lines += ["", "effects, one at a time (open loop, mujoco's commands; max |diff|):"]
        lines.append(
            f"{'effect':<13}" + "".join(f"{f'{c} [{UNITS[c]}]':>11}" for c in DIVERGENCE_CHANNELS)
        )
        for key, e in effects.items():
            lines.append(
                f"{key:<13}"
                + "".join(f"{e['divergence'][c]['max_abs']:>11.3g}" for c in DIVERGENCE_CHANNELS)
            )
    limits = comp.extra.get("rotor_limits")
    if limits:
        lines += ["", "rotor limits (closed loop, rotors vs ideal actuation):"]
        for name, r in limits.items():
            rr = ", ".join(f"{c} {r['rmse_rotors'][c]:.4g} {UNITS[c]}" for c in CHANNELS)
            ri = ", ".join(f"{c} {r['rmse_ideal'][c]:.4g} {UNITS[c]}" for c in CHANNELS)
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
    return lines


def sweep_row_line(row: SweepRow) -> str:
    """One line per amplitude as the sweep goes."""
    rel = row.comparison.rmse_relative_difference()
    return (
        f"A = {row.amplitude:g} rad: status={row.comparison.status}; relative RMSE difference "
        + ", ".join(f"{c} {100 * rel[c]:.1f} %" for c in CHANNELS)
    )


def sweep_summary(sweep: Sweep) -> str:
    """The sweep's table and the first amplitudes at which the models part."""
    first = sweep.first_divergent_amplitude()
    by_channel = ", ".join(
        f"{c} {a:g}" if a is not None else f"{c} none"
        for c, a in sweep.as_json()["first_divergent_amplitude_by_channel"].items()
    )
    return "\n".join(
        [
            "",
            sweep.table(),
            "",
            f"first amplitude with a closed-loop RMSE difference >= {100 * sweep.limit:.0f} %: "
            + (f"{first:g} rad" if first is not None else "none in the sweep"),
            f"per channel [rad]: {by_channel}",
        ]
    )
