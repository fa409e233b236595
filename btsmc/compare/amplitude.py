"""The attitude-amplitude sweep of `btsmc compare --amplitudes`: where the models part.

For each amplitude A [rad], every sine reference on an attitude channel (phi, theta, psi) of the
scenario gets amplitude A (its omega, phase and offset kept; z and non-sine references are left
alone), and the scenario is compared on both plants (btsmc.compare.core.compare: closed loop, and
open-loop replay each way). The table holds, per amplitude and channel, the closed-loop RMSE of
each plant, their relative difference |RMSE_mujoco - RMSE_analytic| / RMSE_analytic, and the
largest open-loop difference. `first_divergent_amplitude` is the smallest amplitude at which the
relative RMSE difference of some channel reaches the limit (10 % by default).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from btsmc import CHANNELS
from btsmc.compare.core import DEFAULT_THRESHOLD, Comparison, compare
from btsmc.errors import BtsmcError
from btsmc.scenario import Scenario, SineRef
from btsmc.units import CHANNEL_UNITS

DEFAULT_AMPLITUDES = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
"""attitude amplitudes [rad] of the sweep"""
DEFAULT_LIMIT = 0.10
"""relative closed-loop RMSE difference at which the models are said to part"""
ATTITUDE = ("phi", "theta", "psi")


def parse_amplitudes(text: str) -> list[float]:
    """'0.05,0.1,...' -> [0.05, 0.1, ...] [rad]; 'default' -> DEFAULT_AMPLITUDES. A ValueError
    names the part that is not a positive finite number (as the --amplitudes option)."""
    if text == "default":
        return list(DEFAULT_AMPLITUDES)
    out = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            raise ValueError(
                f"--amplitudes: {part!r} is not a number (expected e.g. 0.05,0.1,0.5)"
            ) from None
        if not 0.0 < value < math.inf:
            raise ValueError(f"--amplitudes: {part!r} must be a positive amplitude [rad]")
        out.append(value)
    return out


class NoSineReference(BtsmcError, ValueError):
    """The scenario has no sine reference on an attitude channel: nothing to sweep."""


def sine_channels(scenario: Scenario) -> list[str]:
    """The attitude channels whose reference is a sine."""
    refs = scenario.spec.references
    return [c for c in ATTITUDE if isinstance(getattr(refs, c), SineRef)]


def with_attitude_amplitude(scenario: Scenario, amplitude: float) -> Scenario:
    """The scenario with every attitude sine reference at `amplitude` [rad]; its name gets
    '-a<amplitude>' (0.05 -> 'a0p05') so that logs and figures of a sweep do not collide."""
    channels = sine_channels(scenario)
    if not channels:
        raise NoSineReference(
            f"{scenario.path}: references: no attitude channel has a sine reference to sweep"
        )
    tag = f"{amplitude:g}".replace(".", "p").replace("-", "m")
    changes: dict[str, Any] = {f"references.{c}.amplitude": amplitude for c in channels}
    return scenario.derive(name=f"{scenario.name}-a{tag}", **changes)


@dataclass
class SweepRow:
    amplitude: float
    comparison: Comparison

    @property
    def rmse(self) -> dict[str, dict[str, float]]:
        return {p: r.metrics["rmse"] for p, r in self.comparison.closed_loop.items()}

    @property
    def relative(self) -> dict[str, float]:
        return self.comparison.rmse_relative_difference()

    def open_loop_first(self, target: str = "analytic") -> dict[str, float]:
        """First time [s] the open-loop difference passes the threshold (NaN: never)."""
        div = self.comparison.open_loop[target].divergence()
        return {
            c: float(div[c]["t_exceed"]) if div[c]["t_exceed"] is not None else math.nan
            for c in CHANNELS
        }


@dataclass
class Sweep:
    scenario: Scenario
    rows: list[SweepRow] = field(default_factory=list)
    limit: float = DEFAULT_LIMIT

    @property
    def amplitudes(self) -> list[float]:
        return [r.amplitude for r in self.rows]

    def first_divergent_amplitude(self, channels: Sequence[str] = CHANNELS) -> float | None:
        """The smallest amplitude at which |RMSE_m - RMSE_a| / RMSE_a >= limit on any of
        `channels` (None if none does)."""
        for r in sorted(self.rows, key=lambda r: r.amplitude):
            rel = r.relative
            if any(rel[c] >= self.limit for c in channels):
                return r.amplitude
        return None

    def arrays(self) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
        """(rmse[plant] (k, 4), relative (k, 4), open-loop first crossing [s] of phi, theta,
        psi replaying MuJoCo's commands on the analytic plant (k, 3), NaN for never)."""
        rmse = {
            p: np.array([[r.rmse[p][c] for c in CHANNELS] for r in self.rows])
            for p in ("analytic", "mujoco")
        }
        rel = np.array([[r.relative[c] for c in CHANNELS] for r in self.rows])
        ol = np.array([[r.open_loop_first()[c] for c in ATTITUDE] for r in self.rows])
        return rmse, rel, ol

    def table(self) -> str:
        """A Markdown table: amplitude, per channel RMSE analytic / mujoco / relative difference,
        and the open-loop largest attitude difference."""
        head = "| A [rad] | " + " | ".join(
            f"{c} RMSE an. [{CHANNEL_UNITS[c]}] | {c} RMSE mj. [{CHANNEL_UNITS[c]}] | {c} Δrel"
            for c in CHANNELS
        )
        head += " | open loop: first t > thr. [s] | status |"
        sep = "|" + "---|" * (2 + 3 * len(CHANNELS) + 1)
        lines = [head, sep]
        for r in self.rows:
            rm, rel, first = r.rmse, r.relative, r.open_loop_first()
            cells = [f"{r.amplitude:g}"]
            for c in CHANNELS:
                cells += [f"{rm['analytic'][c]:.4g}", f"{rm['mujoco'][c]:.4g}", _pct(rel[c])]
            times = [first[c] for c in ATTITUDE if not math.isnan(first[c])]
            cells.append(f"{min(times):.3g}" if times else "never")
            cells.append(r.comparison.status)
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def as_json(self) -> dict[str, Any]:
        first = self.first_divergent_amplitude()
        return {
            "scenario": self.scenario.name,
            "sweep": {
                "amplitudes": self.amplitudes,
                "limit": self.limit,
                "rmse": {p: [r.rmse[p] for r in self.rows] for p in ("analytic", "mujoco")},
                "rmse_relative_difference": [
                    {c: (v if math.isfinite(v) else None) for c, v in r.relative.items()}
                    for r in self.rows
                ],
            },
            "first_divergent_amplitude": first,
            "first_divergent_amplitude_attitude": self.first_divergent_amplitude(ATTITUDE),
            "first_divergent_amplitude_by_channel": {
                c: self.first_divergent_amplitude((c,)) for c in CHANNELS
            },
        }


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %" if math.isfinite(x) else "inf"


def amplitude_sweep(
    scenario: Scenario,
    amplitudes: Sequence[float] = DEFAULT_AMPLITUDES,
    threshold: float = DEFAULT_THRESHOLD,
    limit: float = DEFAULT_LIMIT,
    on_row: Callable[[SweepRow], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Sweep:
    """Compare the plants at each amplitude; `on_row` hears of each completed row. After
    `should_stop()` no further amplitude starts and an interrupted one is not kept."""
    sweep = Sweep(scenario, limit=limit)
    for a in amplitudes:
        if should_stop is not None and should_stop():
            break
        comp = compare(
            with_attitude_amplitude(scenario, a), threshold=threshold, should_stop=should_stop
        )
        if comp.status == "interrupted":
            break
        row = SweepRow(a, comp)
        sweep.rows.append(row)
        if on_row is not None:
            on_row(row)
    return sweep
