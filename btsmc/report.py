"""Metrics and figures from MCAP logs alone: the library side of `btsmc report`.

A log carries the scenario file's text and the run's plant, actuation and controller
(btsmc/recorders/mcap/metadata.py), so the report rebuilds the scenario from it and replays every
logged sample through the same `RunMetrics` the run used, with the same values (float64 in the
log, t = n * timestep rebuilt exactly). With the default log rate (every control step) the
numbers equal the run's to the last bit; `matches_run` says whether they do. A log written at a
lower `log.rate` holds only every k-th control step: its metrics are then those of the logged
samples, and the report says so.

`report_log(path, prefix)` reads the log once, front to back (btsmc/recorders/mcap/stream.py):
each batch of samples goes through the metrics and into a min/max envelope of at most
`max_points` points per series (btsmc/recorders/minmax.py), which the figures are drawn from,
so its memory does not grow with the log. `report_run(run)` reports a run already read whole
(`btsmc.logread.read_log`) through the same steps.

Figures: the tracking, error and input figures of btsmc/figures.py (the tracking figure also
zoomed on its first `ZOOM_S`, from an envelope of its own), plus the sliding surfaces and
switching (adaptive) gain when the controller logs them ('<channel>.surface',
'<channel>.switching_gain').
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from btsmc import CHANNELS
from btsmc.metrics import RunMetrics
from btsmc.position.metrics import PositionReplay
from btsmc.recorders.envelope import EnvelopeSeries
from btsmc.recorders.mcap.reader import (
    OMEGA,
    REF,
    STATE,
    U_CMD,
    U_REAL,
    LoggedRun,
    RunHeader,
    columns,
    sample_times,
    times_of,
)
from btsmc.recorders.mcap.stream import LogStream
from btsmc.recorders.mcap.topics import diagnostics_message
from btsmc.recorders.minmax import MAX_POINTS, MinMaxEnvelope
from btsmc.scenario import Scenario, ScenarioError, scenario_from_document
from btsmc.yaml_source import parse_yaml

ZOOM_S = 3.0
"""the zoomed tracking figure shows the run's first this many seconds [s]"""
_SERIES = (STATE, REF, U_CMD, U_REAL, OMEGA)
"""the tracking fields behind Recording.x, ref, u_cmd, u_real, omega, in that order (the
columns of btsmc/recorders/envelope.py's SERIES)"""


@dataclass
class LogReport:
    """What `btsmc report` says about one run of a log."""

    log: str
    prefix: str
    scenario: str
    plant: str
    actuation: str
    controller: str
    status: str
    samples: int
    metrics: dict[str, dict[str, Any]]
    """recomputed from the logged samples"""
    run_metrics: dict[str, dict[str, Any]] | None
    """the run's own, from the log's summary record (None: the run never closed)"""
    every_control_step: bool
    figures: list[str] = field(default_factory=list)
    note: str = ""
    yaw_convention: str | None = None
    """the controller's `yaw_convention` as logged (u4's unit), None when the log has none"""

    @property
    def matches_run(self) -> bool | None:
        """True when the recomputed metrics equal the run's exactly; None without a summary."""
        if self.run_metrics is None:
            return None
        run = {k: v for k, v in self.run_metrics.items() if k not in NOT_REPLAYED}
        return _equal(self.metrics, run)

    def as_json(self) -> dict[str, Any]:
        return {
            "log": self.log,
            "prefix": self.prefix,
            "scenario": self.scenario,
            "plant": self.plant,
            "actuation": self.actuation,
            "controller": self.controller,
            "status": self.status,
            "samples": self.samples,
            "metrics": self.metrics,
            "matches_run": self.matches_run,
            "figures": self.figures,
            **({"note": self.note} if self.note else {}),
        }


NOT_REPLAYED = ("estimation_rmse",)
"""run metrics a log's replay does not recompute (docs/metrics.md#estimation)"""


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def scenario_of(run: RunHeader) -> Scenario:
    """The run's scenario, rebuilt from the text in the log, with the run's overrides applied."""
    text = run.info.scenario_text
    where = f"{run.path} (btsmc.run scenario_text)"
    path = Path(run.info.scenario_path) if run.info.scenario_path else None
    doc = parse_yaml(text)
    try:
        scenario = scenario_from_document(doc, where, path, text)
    except ScenarioError as exc:
        if exc.field != "model" or not isinstance(doc.data, dict):
            raise
        doc.data.pop("model", None)  # the model file moved: metrics do not depend on it
        scenario = scenario_from_document(doc, where, path, text)
    return scenario.with_overrides(run.info.plant, run.info.actuation, run.info.controller)


@dataclass
class Recording(EnvelopeSeries):
    """A run's series for figures, as figures.py takes them (the MemoryRecorder attributes):
    t [s]; x, ref (p, 4) in CHANNELS order; u_cmd, u_real (p, 4) as (u1..u4); omega (p, 4)
    [rad/s]; diagnostics (q, k) named by diagnostic_names, at diagnostics_t [s]. Envelopes of
    the logged samples, so p, q <= the report's max_points."""

    diagnostic_names: tuple[str, ...]
    diagnostics_t: np.ndarray
    diagnostics: np.ndarray

    @property
    def n(self) -> int:
        return len(self.t)


class Replay:
    """Takes the run's tracking and diagnostics batches in log-time order: the metrics sample by
    sample, the envelopes for the figures (the whole run, and its first ZOOM_S).

    After the last batch: `metrics.result()`, `samples`, and `recording(whole)` /
    `recording(zoom)` for the figures (empty when `figures` is False)."""

    def __init__(self, header: RunHeader, figures: bool, max_points: int) -> None:
        scenario = scenario_of(header)
        self.metrics = RunMetrics(scenario)
        # a run that flew a position path: its position metrics from /quad/position
        self.position = PositionReplay() if scenario.position_path is not None else None
        self.samples = 0
        self.figures = figures
        info = header.info
        names = info.diagnostic_names
        self.names = names
        n, width = info.n_samples, 4 * len(_SERIES)
        in_zoom = min(n, math.floor(ZOOM_S / info.sample_period_s) + 1)
        self.whole = MinMaxEnvelope(width, max_points, expected=n)
        self.zoom = MinMaxEnvelope(width, max_points, expected=in_zoom)
        self.diag = MinMaxEnvelope(len(names), max_points, expected=n)
        self.zoom_full = False
        self.diag_paths: list[str] = []
        if names:
            message, order = diagnostics_message(info.controller, names)
            by_name = dict(zip(order, message.field_paths, strict=True))
            self.diag_paths = [by_name[k] for k in range(len(names))]  # in names' order

    def tracking(self, t: np.ndarray, rows: np.ndarray) -> None:
        n = len(t)
        x = columns(rows, STATE, n)
        ref = columns(rows, REF, n)
        u = columns(rows, U_CMD, n)
        add = self.metrics.add
        for ti, xi, ri, ui, si in zip(
            t.tolist(),
            x.tolist(),
            ref.tolist(),
            u.tolist(),
            np.asarray(rows["saturated"], dtype=bool).tolist(),
            strict=True,
        ):
            add(ti, tuple(xi), tuple(ri), tuple(ui), si)
        self.samples += n
        if not self.figures:
            return
        values = np.hstack((x, ref, u, columns(rows, U_REAL, n), columns(rows, OMEGA, n)))
        self.whole.add(t, values)
        if not self.zoom_full:
            k = int(np.searchsorted(t, ZOOM_S, side="right"))
            self.zoom.add(t[:k], values[:k])
            self.zoom_full = k < n

    def diagnostics(self, t: np.ndarray, rows: np.ndarray) -> None:
        if self.figures and self.diag_paths:
            self.diag.add(t, columns(rows, self.diag_paths, len(t)))

    def recording(self, envelope: MinMaxEnvelope) -> Recording:
        """The series of `envelope` (self.whole or self.zoom) and the diagnostics, for figures."""
        series = EnvelopeSeries.of(envelope)
        dt, dv = self.diag.points()
        return Recording(
            **vars(series), diagnostic_names=self.names, diagnostics_t=dt, diagnostics=dv
        )


def replay_log(
    path: Path | str,
    prefix: str | None = None,
    figures: bool = True,
    max_points: int = MAX_POINTS,
) -> tuple[RunHeader, Replay]:
    """The run under `prefix` in one pass over its log: its metadata and its Replay."""
    with LogStream(path, prefix) as stream:
        replay = Replay(stream.header, figures, max_points)
        names = ("tracking", "diagnostics") if figures and replay.names else ("tracking",)
        if replay.position is not None:
            names = (*names, "position")
        for batch in stream.batches(names):
            if batch.topic == "tracking":
                replay.tracking(batch.t, batch.rows)
            elif batch.topic == "position":
                replay.position.add(batch.rows)  # type: ignore[union-attr]
            else:
                replay.diagnostics(batch.t, batch.rows)
    return stream.header, replay


def report_log(
    path: Path | str,
    prefix: str | None = None,
    out_dir: Path | None = None,
    figures: bool = True,
    max_points: int = MAX_POINTS,
) -> LogReport:
    """Recompute the metrics of the run under `prefix` in one pass over the log, and draw its
    figures (from envelopes of at most `max_points` points per series) into `out_dir`."""
    header, replay = replay_log(path, prefix, figures, max_points)
    return _report(header, replay, out_dir)


def report_run(
    run: LoggedRun,
    out_dir: Path | None = None,
    figures: bool = True,
    max_points: int = MAX_POINTS,
) -> LogReport:
    """`report_log` for a run already read whole (`btsmc.logread.read_log`)."""
    replay = Replay(run, figures, max_points)
    tracking = run.topics.get("tracking")
    if tracking is not None:
        replay.tracking(sample_times(run), tracking)
    position = run.topics.get("position")
    if position is not None and replay.position is not None:
        replay.position.add(position)
    diag = run.topics.get("diagnostics")
    if diag is not None:
        replay.diagnostics(times_of(run.log_times["diagnostics"], run.info.timestep_s), diag)
    return _report(run, replay, out_dir)


def _report(header: RunHeader, replay: Replay, out_dir: Path | None) -> LogReport:
    info = header.info
    every = math.isclose(info.sample_period_s, info.control_period_s, rel_tol=1e-9)
    status = header.summary["status"] if header.summary else "unclosed"
    note = ""
    if not every:
        k = round(info.sample_period_s / info.control_period_s)
        note = f"logged every {k} control steps: metrics are those of the logged samples"
    if header.summary is None:
        note = (note + "; " if note else "") + "no summary record (a recovered log)"
    report = LogReport(
        log=str(header.path),
        prefix=header.prefix,
        scenario=info.scenario,
        plant=info.plant,
        actuation=info.actuation,
        controller=info.controller,
        status=status,
        samples=replay.samples,
        metrics={
            **replay.metrics.result(),
            **(replay.position.result() if replay.position is not None else {}),
        },
        run_metrics=header.summary_metrics,
        every_control_step=every,
        note=note,
        yaw_convention=_yaw_convention(info.controller_params),
    )
    if replay.figures and replay.samples:
        directory = out_dir if out_dir is not None else header.path.parent
        whole, zoom = replay.recording(replay.whole), replay.recording(replay.zoom)
        report.figures = [str(p) for p in draw_figures(header, whole, zoom, directory)]
    return report


def _yaw_convention(params: dict[str, Any]) -> str | None:
    value = params.get("yaw_convention")
    return str(getattr(value, "value", value)) if value is not None else None


def figure_stem(run: RunHeader) -> str:
    stem = run.path.name.removesuffix(".mcap")
    return f"{stem}{run.prefix.replace('/', '_')}" if run.prefix else stem


def draw_figures(run: RunHeader, whole: Recording, zoom: Recording, directory: Path) -> list[Path]:
    """The figures of btsmc/figures.py for this run, its zoom, and its sliding surfaces and
    gains; `zoom` holds the run's first ZOOM_S."""
    from btsmc import figures

    stem = figure_stem(run)
    info = run.info
    setting = f"{info.plant}/{info.actuation}"
    paths = figures.experiment_figures(
        {info.controller: whole}, stem, directory, setting, ZOOM_S, {info.controller: zoom}
    )
    surfaces = surface_figure(
        whole, f"{info.scenario}: {info.controller} on {setting}, sliding surfaces and gains"
    )
    if surfaces is not None:
        paths.append(figures.save(surfaces, directory / f"{stem}_surface.png"))
    return paths


_SYMBOLS = {"phi": r"\phi", "theta": r"\theta", "psi": r"\psi", "z": "z"}


def surface_figure(data: Recording, title: str) -> Any:
    """s_i (Eq. 18) and the switching gain varpi_i (Eq. 24-25) per channel, when logged:
    one row per channel, the surface on the left, the gain on the right."""
    names = data.diagnostic_names
    if not any(n.endswith(".surface") for n in names):
        return None
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(11, 9), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    for k, c in enumerate(CHANNELS):
        symbol = _SYMBOLS[c]
        for col, (what, label) in enumerate(
            (("surface", f"$s_{{{symbol}}}$"), ("switching_gain", f"$\\varpi_{{{symbol}}}$"))
        ):
            ax = axes[k, col]
            name = f"{c}.{what}"
            if name in names:
                ax.plot(data.diagnostics_t, data.diagnostics[:, names.index(name)], lw=0.7)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_title("sliding surface s (Eq. 18)", fontsize=9)
    axes[0, 1].set_title("switching gain (Eq. 24-25)", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
