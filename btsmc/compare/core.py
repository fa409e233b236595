"""The analytic model against rigid-body physics: closed-loop runs and open-loop replays.

Closed loop: the same scenario, controller and actuation on both plants, metrics side by side.

Open loop: each closed-loop run's applied w_i^2 [rad^2/s^2] (under `ideal` actuation, u1..u4
through Eq. 10) is replayed on the other plant (btsmc/compare/replay.py). Per channel (phi, theta,
psi [rad], z, x, y [m]) the comparison reports the largest and the RMS difference of the two
trajectories and the first time the difference exceeds a threshold.

The effect studies (btsmc/compare/effects.py, docs/analytic-vs-mujoco.md) build on this.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from btsmc import CHANNELS
from btsmc.compare.replay import ReplayRecorder, every_control_step, replay
from btsmc.loop import RunResult
from btsmc.plants import make_plant
from btsmc.recorders.base import Recorder
from btsmc.scenario import Scenario
from btsmc.simulation import simulate

DIVERGENCE_CHANNELS = ("phi", "theta", "psi", "z", "x", "y")
"""Compared outputs: the controlled channels [rad, rad, rad, m] and the uncontrolled x, y [m]."""
DEFAULT_THRESHOLD = 0.01
"""|difference| whose first crossing is reported [rad on angles, m on z, x, y]"""
COMPARED_PLANTS = ("mujoco", "analytic")
"""the two compared plants, in the order they run (and appear in the compare log)"""


def other_plant(name: str) -> str:
    """'analytic' for 'mujoco' and the other way round."""
    return COMPARED_PLANTS[1] if name == COMPARED_PLANTS[0] else COMPARED_PLANTS[0]


# --- divergence --------------------------------------------------------------------------------


def divergence(
    t: np.ndarray, a: np.ndarray, b: np.ndarray, threshold: float = DEFAULT_THRESHOLD
) -> dict[str, dict[str, float | None]]:
    """Per channel of DIVERGENCE_CHANNELS: max |a - b|, RMS of a - b over the common samples, and
    t_exceed, the first time [s] |a - b| > threshold (None if never)."""
    n = min(len(t), len(a), len(b))
    diff = np.abs(a[:n] - b[:n])
    out: dict[str, dict[str, float | None]] = {}
    for i, c in enumerate(DIVERGENCE_CHANNELS):
        d = diff[:, i]
        over = np.flatnonzero(d > threshold)
        out[c] = {
            "max_abs": float(d.max()) if n else 0.0,
            "rms": float(math.sqrt(float(np.mean(d * d)))) if n else 0.0,
            "t_exceed": float(t[over[0]]) if over.size else None,
        }
    return out


def rmse_relative_difference(
    analytic: dict[str, dict[str, float]], mujoco: dict[str, dict[str, float]]
) -> dict[str, float]:
    """|RMSE_mujoco - RMSE_analytic| / RMSE_analytic per channel (the paper's model as the base)."""
    out = {}
    for c in CHANNELS:
        a, m = analytic["rmse"][c], mujoco["rmse"][c]
        out[c] = abs(m - a) / a if a > 0.0 else (0.0 if m == 0.0 else math.inf)
    return out


# --- the comparison ----------------------------------------------------------------------------


@dataclass
class OpenLoop:
    """Commands recorded in closed loop on `source`, replayed open loop on `target`."""

    source: str
    target: str
    replayed: str
    """'omega_sq' (rotors actuation) or 'u' (ideal: w_i^2 stand one to one for u1..u4)"""
    threshold: float
    t: np.ndarray
    source_outputs: np.ndarray
    target_outputs: np.ndarray
    status: str
    message: str

    @property
    def difference(self) -> np.ndarray:
        n = len(self.target_outputs)
        return self.target_outputs - self.source_outputs[:n]

    def divergence(self) -> dict[str, dict[str, float | None]]:
        return divergence(self.t, self.target_outputs, self.source_outputs, self.threshold)

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "source": self.source,
            "replayed": self.replayed,
            "status": self.status,
            "samples": len(self.t),
            "duration_s": float(self.t[-1]) if len(self.t) else 0.0,
            "threshold": self.threshold,
            "divergence": self.divergence(),
        }
        if self.message:
            out["message"] = self.message
        return out


@dataclass
class Comparison:
    """Both plants on one scenario: closed-loop runs, open-loop replays, and the MCAP log."""

    scenario: Scenario
    closed_loop: dict[str, RunResult]
    recordings: dict[str, ReplayRecorder]
    open_loop: dict[str, OpenLoop]
    """keyed by the plant that replayed the other plant's commands"""
    wall_s: float = 0.0
    log: str | None = None
    logs: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)
    stopped: str = ""
    """where a study (btsmc.compare.study.study) was stopped: 'comparison', 'effects' or ''"""

    @property
    def status(self) -> str:
        states = {r.status for r in self.closed_loop.values()}
        states |= {o.status for o in self.open_loop.values() if o.status == "interrupted"}
        if len(self.closed_loop) < len(COMPARED_PLANTS):
            states.add("interrupted")
        for worst in ("interrupted", "failed", "lost"):  # a lost vehicle: btsmc/envelope.py
            if worst in states:
                return worst
        return "ok" if states <= {"ok"} else "failed"

    @property
    def exit_code(self) -> int:
        return max((r.exit_code for r in self.closed_loop.values()), default=0)

    def rmse_relative_difference(self) -> dict[str, float]:
        return rmse_relative_difference(
            self.closed_loop["analytic"].metrics, self.closed_loop["mujoco"].metrics
        )

    def closed_loop_divergence(self) -> dict[str, dict[str, float | None]]:
        """The two closed-loop trajectories' difference per channel (mujoco minus analytic)."""
        a, m = self.recordings["analytic"], self.recordings["mujoco"]
        threshold = next(iter(self.open_loop.values())).threshold if self.open_loop else 0.01
        return divergence(a.t, m.outputs(), a.outputs(), threshold)

    def as_json(self) -> dict[str, Any]:
        closed = {}
        for name, r in self.closed_loop.items():
            closed[name] = {
                "status": r.status,
                "steps": r.steps,
                "wall_s": round(r.wall_s, 6),
                "metrics": r.metrics,
                **({"message": r.message} if r.message else {}),
            }
        s = self.scenario
        return {
            "scenario": s.name,
            "actuation": s.actuation,
            "controller": s.controller,
            "status": self.status,
            "log": self.log,
            "wall_s": round(self.wall_s, 6),
            "open_loop": {name: o.as_json() for name, o in self.open_loop.items()},
            "closed_loop": closed,
            "rmse_relative_difference": finite(self.rmse_relative_difference()),
            "closed_loop_divergence": self.closed_loop_divergence(),
            **({"logs": self.logs} if len(self.logs) > 1 else {}),
            **self.extra,
        }


def finite(values: dict[str, float]) -> dict[str, float | None]:
    """The values with inf and NaN as None (JSON has neither)."""
    return {k: (v if math.isfinite(v) else None) for k, v in values.items()}


def compare(
    scenario: Scenario,
    log_recorders: Callable[[str], Sequence[Recorder]] | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    engine: str = "auto",
) -> Comparison:
    """Run `scenario` in closed loop on both plants (with its own controller and actuation; apply
    `Scenario.with_overrides` first to change them), then replay each run's commands open loop on
    the other plant.

    `log_recorders(plant)` gives the extra recorders (an MCAP writer) for that plant's run.
    `progress(n)` hears of the physics steps of both closed-loop runs, counted together (up to
    2 n_steps).
    `should_stop()` ends the comparison early (status 'interrupted', parts missing).
    `engine`: what flies the closed-loop runs (btsmc.simulate's `engine`).
    """
    wall0 = time.perf_counter()
    base = every_control_step(scenario)
    closed: dict[str, RunResult] = {}
    recordings: dict[str, ReplayRecorder] = {}
    for i, name in enumerate(COMPARED_PLANTS):
        s = base.with_overrides(plant=name)
        rec = ReplayRecorder()
        extra = list(log_recorders(name)) if log_recorders is not None else []
        counted = _offset(progress, i * base.n_steps) if progress is not None else None
        closed[name] = simulate(
            s, recorders=[rec, *extra], progress=counted, should_stop=should_stop, engine=engine
        )
        recordings[name] = rec
        if closed[name].status == "interrupted":
            break
    open_loop = {}
    for target in COMPARED_PLANTS if len(closed) == len(COMPARED_PLANTS) else ():
        source = other_plant(target)
        rec = recordings[source]
        plant = make_plant(base, name=target)
        r = replay(base, plant, rec.omega_sq, should_stop)
        open_loop[target] = OpenLoop(
            source=source,
            target=target,
            replayed="u" if scenario.actuation == "ideal" else "omega_sq",
            threshold=threshold,
            t=r.t,
            source_outputs=rec.outputs(),
            target_outputs=r.outputs,
            status=r.status,
            message=r.message,
        )
    return Comparison(
        scenario=base,
        closed_loop=closed,
        recordings=recordings,
        open_loop=open_loop,
        wall_s=time.perf_counter() - wall0,
    )


def _offset(progress: Callable[[int], None], steps: int) -> Callable[[int], None]:
    """`progress` told of `steps` more physics steps than it hears of (the runs before)."""
    return lambda done: progress(steps + done)
