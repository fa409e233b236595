"""Figures of `btsmc compare`: open-loop differences, closed-loop overlays, effects, the sweep.

Small PNGs (dpi 100) named compare-<scenario>-<what>.png, written with matplotlib's Agg backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from btsmc import CHANNELS
from btsmc.compare.core import DIVERGENCE_CHANNELS, Comparison
from btsmc.compare.effects import EffectResult
from btsmc.scenario import Scenario
from btsmc.units import OUTPUT_UNITS as UNITS

if TYPE_CHECKING:
    from btsmc.compare.amplitude import Sweep

DPI = 100
COLOURS = {"analytic": "tab:blue", "mujoco": "tab:orange"}


def figure_path(directory: Path, scenario: Scenario, what: str) -> Path:
    """docs/figures-style name: compare-<scenario>-<what>.png."""
    return directory / f"compare-{scenario.name}-{what}.png"


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def open_loop_plot(comp: Comparison) -> plt.Figure:
    """|difference| over time per channel, both replay directions, log scale, threshold line;
    a replay that ended early (lost past the flight envelope, or failed) is marked where it
    ended: a dashed vertical line in the target plant's colour and a cross on its last point."""
    fig, axes = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    for i, (ax, c) in enumerate(zip(axes.T.flat, DIVERGENCE_CHANNELS, strict=True)):
        for target, o in comp.open_loop.items():
            d = np.maximum(np.abs(o.difference[:, i]), 1e-12)
            colour = COLOURS[target]
            ax.semilogy(o.t, d, color=colour, lw=0.8, label=f"{o.source} commands on {target}")
            if o.status != "ok" and len(o.t):
                end = float(o.t[-1])
                ax.axvline(end, color=colour, ls="--", lw=1.0)
                ax.plot(
                    [end],
                    [d[-1]],
                    "x",
                    color=colour,
                    ms=7,
                    label=f"{target} {o.status} at {end:.3g} s",
                )
            thr = o.threshold
        ax.axhline(thr, color="k", ls=":", lw=0.8, label=f"threshold {thr:g}")
        ax.set_ylabel(f"|Δ{c}| [{UNITS[c]}]")
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    ended = [
        f"{t} replay {o.status}: {o.message}" for t, o in comp.open_loop.items() if o.status != "ok"
    ]
    title = f"{comp.scenario.name}: open-loop replay, difference between the plants"
    fig.suptitle(title + "".join(f"\n{line}" for line in ended), fontsize=10 if ended else None)
    return fig


def open_loop_figure(comp: Comparison, directory: Path) -> Path:
    """`open_loop_plot` as compare-<scenario>-open-loop.png."""
    return _save(open_loop_plot(comp), figure_path(directory, comp.scenario, "open-loop"))


PLANT_LINES = {
    "mujoco": {"ls": "-", "lw": 2.2, "alpha": 0.55, "zorder": 2},
    "analytic": {"ls": "--", "lw": 1.0, "alpha": 1.0, "zorder": 3},
}
"""the closed-loop lines: MuJoCo's wide and light underneath, the analytic one thin and dashed
on top, so that each shows where the two lie on one another"""


def closed_loop_plot(comp: Comparison) -> plt.Figure:
    """Each channel of both closed-loop runs over the reference, and their tracking errors."""
    fig, axes = plt.subplots(4, 2, figsize=(10, 8), sharex=True)
    for i, c in enumerate(CHANNELS):
        ax, ae = axes[i, 0], axes[i, 1]
        for name, rec in comp.recordings.items():
            style = PLANT_LINES.get(name, {})
            ax.plot(rec.t, rec.x[:, i], color=COLOURS.get(name), label=name, **style)
            ae.plot(rec.t, rec.error[:, i], color=COLOURS.get(name), label=name, **style)
        rec = next(iter(comp.recordings.values()))
        ax.plot(rec.t, rec.ref[:, i], "k:", lw=0.8, label="reference", zorder=4)
        ax.set_ylabel(f"{c} [{UNITS[c]}]")
        ae.set_ylabel(f"e_{c} [{UNITS[c]}]")
        ax.grid(True, alpha=0.3)
        ae.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(
        f"{comp.scenario.name}: closed loop, {comp.scenario.controller} on both plants "
        f"({comp.scenario.actuation})"
    )
    return fig


def closed_loop_figure(comp: Comparison, directory: Path) -> Path:
    """`closed_loop_plot` as compare-<scenario>-closed-loop.png."""
    return _save(closed_loop_plot(comp), figure_path(directory, comp.scenario, "closed-loop"))


def xy_figure(comp: Comparison, directory: Path) -> Path:
    """The uncontrolled x-y drift: closed-loop top view, the closed-loop |difference| of x and y
    over time, and the open-loop top view."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for name, rec in comp.recordings.items():
        axes[0].plot(
            rec.position[:, 0],
            rec.position[:, 1],
            color=COLOURS[name],
            label=name,
            ls="-" if name == "mujoco" else "--",
        )
    axes[0].set_title("closed loop")
    a, m = comp.recordings["analytic"], comp.recordings["mujoco"]
    n = min(len(a.t), len(m.t))
    for i, label in ((0, "x"), (1, "y")):
        d = np.abs(m.position[:n, i] - a.position[:n, i])
        axes[1].semilogy(a.t[:n], np.maximum(d, 1e-12), lw=0.9, label=f"|Δ{label}| [m]")
    d_att = np.abs(m.x[:n, :3] - a.x[:n, :3]).max(axis=1)
    axes[1].semilogy(
        a.t[:n], np.maximum(d_att, 1e-12), lw=0.8, color="0.5", label="max |Δ angle| [rad]"
    )
    axes[1].set_title("closed loop: mujoco − analytic")
    axes[1].set_xlabel("t [s]")
    axes[1].grid(True, which="major", alpha=0.3)
    axes[1].legend(fontsize=7)
    for target, o in comp.open_loop.items():
        axes[2].plot(
            o.source_outputs[:, 4],
            o.source_outputs[:, 5],
            color=COLOURS[o.source],
            label=f"{o.source} (closed loop)",
        )
        axes[2].plot(
            o.target_outputs[:, 4],
            o.target_outputs[:, 5],
            color=COLOURS[target],
            ls="--",
            label=f"{target} replaying {o.source}",
        )
    axes[2].set_title("open loop")
    for ax in (axes[0], axes[2]):
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.axis("equal")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{comp.scenario.name}: x-y drift (not controlled)")
    return _save(fig, figure_path(directory, comp.scenario, "xy"))


def effect_figure(result: EffectResult, scenario_name: str, directory: Path) -> Path:
    """|difference| over time per channel for one isolated effect."""
    fig, axes = plt.subplots(1, 1, figsize=(7, 3.2))
    n = len(result.difference)
    for i, c in enumerate(DIVERGENCE_CHANNELS):
        d = np.abs(result.difference[:, i])
        axes.semilogy(result.t[:n], np.maximum(d, 1e-14), lw=0.8, label=f"{c} [{UNITS[c]}]")
    axes.axhline(result.threshold, color="k", ls=":", lw=0.8)
    axes.set_xlabel("t [s]")
    axes.set_ylabel("|difference|")
    axes.set_title(f"{scenario_name}: {result.effect.title}", fontsize=9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=7, ncol=3)
    path = directory / f"compare-{scenario_name}-effect-{result.effect.key}.png"
    return _save(fig, path)


def sweep_figure(
    scenario_name: str,
    amplitudes: Sequence[float],
    rmse: dict[str, np.ndarray],
    relative: np.ndarray,
    open_loop_first: np.ndarray,
    directory: Path,
    limit: float,
    threshold: float,
) -> Path:
    """Closed-loop RMSE of both plants, their relative difference, and the open-loop first time
    the attitude difference passes the threshold, against the attitude amplitude. rmse[plant] and
    relative are (k, 4) in CHANNELS order; open_loop_first is (k, 3) [s] (NaN: never) for phi,
    theta, psi, replaying MuJoCo's commands on the analytic plant."""
    a = np.asarray(amplitudes)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for i, c in enumerate(CHANNELS):
        colour = f"C{i}"
        for name, ls in (("analytic", "-"), ("mujoco", "--")):
            axes[0].semilogy(a, rmse[name][:, i], ls, color=colour, marker=".", label=f"{c} {name}")
        axes[1].semilogy(a, np.maximum(relative[:, i], 1e-6), color=colour, marker=".", label=c)
        if i < 3:
            axes[2].semilogy(a, open_loop_first[:, i], color=colour, marker=".", label=c)
    axes[1].axhline(limit, color="k", ls=":", lw=0.8, label=f"{limit:.0%}")
    axes[0].set_title("closed loop: RMSE (solid analytic, dashed MuJoCo)", fontsize=9)
    axes[1].set_title("closed loop: |RMSE_mj − RMSE_an| / RMSE_an", fontsize=9)
    axes[2].set_title(f"open loop: first t with |Δ| > {threshold:g} rad [s]", fontsize=9)
    for ax in axes:
        ax.set_xlabel("attitude amplitude [rad]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    fig.suptitle(f"{scenario_name}: where the two models part")
    return _save(fig, directory / f"compare-{scenario_name}-amplitude-sweep.png")


def comparison_figures(
    comp: Comparison, effects: Sequence[EffectResult], directory: Path
) -> list[Path]:
    """The figures of one comparison: open loop, closed loop, x-y drift, then one per effect."""
    paths = [
        open_loop_figure(comp, directory),
        closed_loop_figure(comp, directory),
        xy_figure(comp, directory),
    ]
    return paths + [effect_figure(r, comp.scenario.name, directory) for r in effects]


def sweep_outputs(sweep: Sweep, directory: Path, threshold: float) -> list[Path]:
    """The amplitude sweep's figure and its Markdown table (compare-<scenario>-amplitude-sweep
    .png and .md)."""
    name = sweep.scenario.name
    rmse, rel, ol = sweep.arrays()
    figure = sweep_figure(name, sweep.amplitudes, rmse, rel, ol, directory, sweep.limit, threshold)
    table = directory / f"compare-{name}-amplitude-sweep.md"
    table.write_text(sweep.table() + "\n", encoding="utf-8")
    return [figure, table]
