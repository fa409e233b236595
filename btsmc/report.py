"""Metrics and figures from MCAP logs alone: the library side of `btsmc report`.

A log carries the scenario file's text and the run's plant, actuation and controller
(btsmc/recorders/mcap.py), so the report rebuilds the scenario from it and replays every logged
sample through the same `RunMetrics` the run used, with the same values (float64 in the log,
t = n * timestep rebuilt exactly). With the default log rate (every control step) the numbers
equal the run's to the last bit; `matches_run` says whether they do. A log written at a lower
`log.rate` holds only every k-th control step: its metrics are then those of the logged samples,
and the report says so.

Figures: the tracking, error and input figures of btsmc/figures.py, plus the sliding surfaces
and switching (adaptive) gain when the controller logs them ('<channel>.surface',
'<channel>.switching_gain').
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from btsmc import CHANNELS
from btsmc.logread import LoggedRun, read_logs
from btsmc.metrics import RunMetrics
from btsmc.scenario import Scenario, ScenarioError, scenario_from_document
from btsmc.yaml_source import parse_yaml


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

    @property
    def matches_run(self) -> bool | None:
        """True when the recomputed metrics equal the run's exactly; None without a summary."""
        if self.run_metrics is None:
            return None
        return _equal(self.metrics, self.run_metrics)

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


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def scenario_of(run: LoggedRun) -> Scenario:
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


def replay_metrics(run: LoggedRun, scenario: Scenario | None = None) -> dict[str, dict[str, Any]]:
    """Every logged sample through RunMetrics, in order: the run's metrics from the log alone."""
    metrics = RunMetrics(scenario if scenario is not None else scenario_of(run))
    data = run.data
    t = data.t.tolist()
    x = data.x.tolist()
    ref = data.ref.tolist()
    u = data.u_cmd.tolist()
    sat = data.saturated.tolist()
    add = metrics.add
    for i in range(len(t)):
        add(t[i], tuple(x[i]), tuple(ref[i]), tuple(u[i]), sat[i])
    return metrics.result()


def report_run(run: LoggedRun, out_dir: Path | None = None, figures: bool = True) -> LogReport:
    """Recompute the metrics of one logged run; draw its figures into `out_dir`."""
    scenario = scenario_of(run)
    metrics = replay_metrics(run, scenario)
    info = run.info
    every = math.isclose(info.sample_period_s, info.control_period_s, rel_tol=1e-9)
    status = run.summary["status"] if run.summary else "unclosed"
    note = ""
    if not every:
        k = round(info.sample_period_s / info.control_period_s)
        note = f"logged every {k} control steps: metrics are those of the logged samples"
    if run.summary is None:
        note = (note + "; " if note else "") + "no summary record (a recovered log)"
    report = LogReport(
        log=str(run.path),
        prefix=run.prefix,
        scenario=info.scenario,
        plant=info.plant,
        actuation=info.actuation,
        controller=info.controller,
        status=status,
        samples=run.data.n,
        metrics=metrics,
        run_metrics=run.summary_metrics,
        every_control_step=every,
        note=note,
    )
    if figures and run.data.n:
        directory = out_dir if out_dir is not None else run.path.parent
        report.figures = [str(p) for p in draw_figures(run, directory)]
    return report


def report_logs(
    paths: list[Path], out_dir: Path | None = None, figures: bool = True
) -> list[LogReport]:
    """One LogReport per run of every log, in order."""
    return [report_run(run, out_dir, figures) for path in paths for run in read_logs(path)]


def figure_stem(run: LoggedRun) -> str:
    stem = run.path.name.removesuffix(".mcap")
    return f"{stem}{run.prefix.replace('/', '_')}" if run.prefix else stem


def draw_figures(run: LoggedRun, directory: Path) -> list[Path]:
    """The figures of btsmc/figures.py for this run, and its sliding surfaces and gains."""
    from btsmc import figures

    stem = figure_stem(run)
    recordings = {run.info.controller: run.data}
    setting = f"{run.info.plant}/{run.info.actuation}"
    paths = figures.experiment_figures(recordings, stem, directory, setting)
    info = run.info
    surfaces = surface_figure(
        run, f"{info.scenario}: {info.controller} on {setting}, sliding surfaces and gains"
    )
    if surfaces is not None:
        paths.append(figures.save(surfaces, directory / f"{stem}_surface.png"))
    return paths


_SYMBOLS = {"phi": r"\phi", "theta": r"\theta", "psi": r"\psi", "z": "z"}


def surface_figure(run: LoggedRun, title: str) -> Any:
    """s_i (Eq. 18) and the switching gain varpi_i (Eq. 24-25) per channel, when logged:
    one row per channel, the surface on the left, the gain on the right."""
    names = run.data.diagnostic_names
    if not any(n.endswith(".surface") for n in names):
        return None
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(11, 9), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    data = run.data
    for k, c in enumerate(CHANNELS):
        symbol = _SYMBOLS[c]
        for col, (what, label) in enumerate(
            (("surface", f"$s_{{{symbol}}}$"), ("switching_gain", f"$\\varpi_{{{symbol}}}$"))
        ):
            ax = axes[k, col]
            name = f"{c}.{what}"
            if name in names:
                ax.plot(data.t, data.diagnostics[:, names.index(name)], lw=0.7)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_title("sliding surface s (Eq. 18)", fontsize=9)
    axes[0, 1].set_title("switching gain (Eq. 24-25)", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
