"""Figures like the paper's Figs 2-11: tracking, tracking error and control input per channel,
the controllers overlaid (matplotlib, Agg backend, PNG).

Every function takes "recordings": objects with the MemoryRecorder attributes t [s], x, ref
(n, 4) in CHANNELS order, u_cmd, u_real (n, 4) as (u1..u4), omega, diagnostics and
diagnostic_names, keyed by controller name. `btsmc report` can hand it recordings read back from
MCAP logs and get the same pictures.

The recordings hold every sample or their min/max envelope (btsmc/recorders/envelope.py, what
`btsmc paper` and `btsmc report` draw from), never one sample in k: a signal that alternates on
every control step, like SMC's chattering input, is drawn as the band it spans.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from btsmc import CHANNELS

CHANNEL_LABELS = {
    "phi": r"$\phi$ [rad]",
    "theta": r"$\theta$ [rad]",
    "psi": r"$\psi$ [rad]",
    "z": "z [m]",
}
ERROR_LABELS = {
    "phi": r"$e_\phi$ [rad]",
    "theta": r"$e_\theta$ [rad]",
    "psi": r"$e_\psi$ [rad]",
    "z": "$e_z$ [m]",
}
INPUT_OF_CHANNEL = {"phi": 1, "theta": 2, "psi": 3, "z": 0}
"""column of (u1..u4) that drives each channel: phi u2, theta u3, psi u4, z u1"""
INPUT_LABELS = {
    "phi": "$u_2$ [N]",
    "theta": "$u_3$ [N]",
    "psi": "$u_4$",
    "z": "$u_1$ [N]",
}
CONTROLLER_STYLE = {
    "pid": {"color": "tab:blue", "label": "PID"},
    "smc": {"color": "tab:green", "label": "SMC"},
    "btsmc": {"color": "tab:red", "label": "BTSMC"},
}
KINDS = ("tracking", "error", "input")
DPI = 100


class _Window:
    """The samples of a recording up to t_max [s] (all of them when t_max is None)."""

    def __init__(self, rec: Any, t_max: float | None) -> None:
        n = len(rec.t) if t_max is None else int(np.searchsorted(rec.t, t_max, side="right"))
        self.t = rec.t[:n]
        self.x = rec.x[:n]
        self.ref = rec.ref[:n]
        self.u_cmd = rec.u_cmd[:n]
        self.u_real = rec.u_real[:n]


def _style(name: str) -> dict[str, Any]:
    return CONTROLLER_STYLE.get(name, {"label": name})


def _grid(title: str) -> tuple[Any, np.ndarray]:
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True, constrained_layout=True)
    fig.suptitle(title)
    return fig, axes


def tracking_figure(recordings: Mapping[str, Any], title: str, t_max: float | None = None) -> Any:
    """Each channel's output against its reference, one panel per channel (Figs 2, 5, 7, 10);
    up to `t_max` [s] when given (a zoom on the transient)."""
    recordings = {k: _Window(r, t_max) for k, r in recordings.items()}
    fig, axes = _grid(title)
    first = next(iter(recordings.values()))
    for k, c in enumerate(CHANNELS):
        ax = axes[k]
        ax.plot(first.t, first.ref[:, k], color="black", linestyle="--", lw=1.2, label="reference")
        for name, rec in recordings.items():
            ax.plot(rec.t, rec.x[:, k], lw=1.0, **_style(name))
        ax.set_ylabel(CHANNEL_LABELS[c])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return fig


def error_figure(recordings: Mapping[str, Any], title: str, t_max: float | None = None) -> Any:
    """The tracking error e = x - x_d per channel (Figs 3, 6, 8, 11)."""
    recordings = {k: _Window(r, t_max) for k, r in recordings.items()}
    fig, axes = _grid(title)
    for k, c in enumerate(CHANNELS):
        ax = axes[k]
        for name, rec in recordings.items():
            ax.plot(rec.t, rec.x[:, k] - rec.ref[:, k], lw=1.0, **_style(name))
        ax.set_ylabel(ERROR_LABELS[c])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return fig


def input_figure(
    recordings: Mapping[str, Any], title: str, realised: bool = False, t_max: float | None = None
) -> Any:
    """Each channel's own input (phi u2, theta u3, psi u4, z u1), commanded or realised by the
    rotors (Figs 4, 9; the paper shows BTSMC alone, we overlay the three)."""
    recordings = {k: _Window(r, t_max) for k, r in recordings.items()}
    fig, axes = _grid(title)
    for k, c in enumerate(CHANNELS):
        ax = axes[k]
        col = INPUT_OF_CHANNEL[c]
        for name, rec in recordings.items():
            u = rec.u_real if realised else rec.u_cmd
            ax.plot(rec.t, u[:, col], lw=0.6, alpha=0.8, **_style(name))
        ax.set_ylabel(INPUT_LABELS[c])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return fig


def save(fig: Any, path: Path) -> Path:
    """Write `fig` as PNG at DPI and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def experiment_figures(
    recordings: Mapping[str, Any],
    experiment: str,
    directory: Path,
    setting: str = "",
    zoom_s: float | None = 3.0,
    zoom: Mapping[str, Any] | None = None,
) -> list[Path]:
    """The tracking, error and input figures of one experiment, as
    `<directory>/<experiment>_<kind>.png`, and the tracking figure's first `zoom_s` seconds as
    `<experiment>_tracking_zoom.png` (drawn from `zoom`, recordings of those seconds alone, when
    given: an envelope of the whole run is coarser there); returns the paths written."""
    suffix = f" ({setting})" if setting else ""
    makers = {
        "tracking": (tracking_figure, "tracking"),
        "error": (error_figure, "tracking error"),
        "input": (input_figure, "control input"),
    }
    out = []
    for kind in KINDS:
        make, what = makers[kind]
        fig = make(recordings, f"{experiment}: {what}{suffix}")
        out.append(save(fig, directory / f"{experiment}_{kind}.png"))
    if zoom_s is not None:
        fig = tracking_figure(
            zoom if zoom is not None else recordings,
            f"{experiment}: tracking, first {zoom_s:g} s{suffix}",
            t_max=zoom_s,
        )
        out.append(save(fig, directory / f"{experiment}_tracking_zoom.png"))
    return out
