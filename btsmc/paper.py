"""The paper's four experiments with the three controllers, and Tables 2-3 beside the paper's.

`run_paper` runs paper-step, paper-step-disturbed, paper-sine and paper-sine-disturbed (the bundled
scenarios, docs/btsmc.md#section-4-experiments) with PID, SMC and BTSMC: 12 runs, each logged to
MCAP by `btsmc.simulate`. `rmse_table` prints Table 2 (step) or Table 3 (sine) with the
paper's value and our/paper ratio in every cell (docs/btsmc.md#paper-tables); `improvement_lines`
gives BTSMC's RMSE over each baseline's per channel ("×0.72 (28.0 % lower)", "×94.6 worse") and,
beside the paper's, its "average improvement" (the mean of the per-channel percentages,
docs/btsmc.md#paper-tables), a number that one channel much worse can drive to -10^4 %;
`further_metrics_table` the rest of RunMetrics (max |e|, overshoot, settling, effort, chattering,
saturation), each with its unit (btsmc/units.py). The figures are drawn from a min/max envelope
of every control step (btsmc/recorders/envelope.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from btsmc import CHANNELS
from btsmc.data import data_root
from btsmc.loop import RunResult
from btsmc.recorders.base import Recorder
from btsmc.recorders.envelope import EnvelopeRecorder
from btsmc.recorders.thinned import LoggedAs
from btsmc.scenario import Scenario, load_scenario
from btsmc.simulation import simulate
from btsmc.units import CHANNEL_UNITS, input_label

SCENARIO_DIR = data_root() / "scenarios"
EXPERIMENT_FILES = {
    "paper-step": "paper_step.yaml",
    "paper-step-disturbed": "paper_step_disturbed.yaml",
    "paper-sine": "paper_sine.yaml",
    "paper-sine-disturbed": "paper_sine_disturbed.yaml",
}
EXPERIMENTS = tuple(EXPERIMENT_FILES)
CONTROLLER_ORDER = ("pid", "smc", "btsmc")
CONTROLLER_LABELS = {"pid": "PID", "smc": "SMC", "btsmc": "BTSMC"}

PAPER_TABLE_2 = {
    "pid": {"phi": 0.01335, "theta": 0.00593, "psi": 0.00981, "z": 0.00132},
    "smc": {"phi": 0.01050, "theta": 0.00592, "psi": 0.00926, "z": 0.00117},
    "btsmc": {"phi": 0.01028, "theta": 0.00583, "psi": 0.00732, "z": 0.00115},
}
"""Table 2 of the paper: RMSE of the step response (docs/btsmc.md#paper-tables)"""
PAPER_TABLE_3 = {
    "pid": {"phi": 1.16690, "theta": 1.44250, "psi": 1.94510, "z": 0.22968},
    "smc": {"phi": 0.12071, "theta": 0.12393, "psi": 0.11346, "z": 0.20343},
    "btsmc": {"phi": 0.05263, "theta": 0.05235, "psi": 0.00685, "z": 0.19168},
}
"""Table 3 of the paper: RMSE of the sinusoidal response (docs/btsmc.md#paper-tables)"""
PAPER_TABLES = {"paper-step": ("Table 2", PAPER_TABLE_2), "paper-sine": ("Table 3", PAPER_TABLE_3)}
PAPER_IMPROVEMENT = {
    ("paper-step", "pid"): 15.74,
    ("paper-step", "smc"): 6.57,
    ("paper-sine", "pid"): 77.01,
    ("paper-sine", "smc"): 53.47,
}
"""the paper's average BTSMC improvement [%], the mean of the per-channel percentages"""

ZOOM_S = 3.0
"""the zoomed tracking figure shows each experiment's first this many seconds [s]"""


@dataclass
class PaperRun:
    """One of the 12 runs: which experiment, which controller, and its result."""

    experiment: str
    controller: str
    scenario: Scenario
    result: RunResult


def load_experiments(directory: Path = SCENARIO_DIR) -> dict[str, Scenario]:
    """The four bundled scenarios, by name (raises ScenarioError on a bad file)."""
    return {name: load_scenario(directory / f) for name, f in EXPERIMENT_FILES.items()}


def _starting_before(items: list[dict[str, Any]], end_s: float) -> list[dict[str, Any]]:
    """The timed entries (disturbances, gusts) of a scenario's mapping that start before end_s."""
    return [d for d in items if d.get("start", 0.0) < end_s]


def shortened(scenario: Scenario, duration_s: float | None, timestep_s: float | None) -> Scenario:
    """The scenario with another duration and/or time step (quick looks; the tables need the
    defaults). Disturbances starting after the new end simply never act; the derived scenario's
    text (in each log's metadata) says what was run."""
    changes: dict[str, Any] = {}
    if duration_s is not None:
        changes["duration"] = duration_s
    if timestep_s is not None:
        changes["timestep"] = timestep_s
        changes["control_period"] = None
    if duration_s is not None:
        # a disturbance or a gust past the new end would be refused at load: it never acts, so
        # drop it
        pushes = scenario.data.get("disturbances") or []
        kept = _starting_before(pushes, duration_s)
        if len(kept) != len(pushes):
            changes["disturbances"] = kept
        gusts = (scenario.data.get("wind") or {}).get("gusts") or []
        kept_gusts = _starting_before(gusts, duration_s)
        if len(kept_gusts) != len(gusts):
            changes["wind.gusts"] = kept_gusts
    return scenario.derive(**changes) if changes else scenario


def figure_run(
    scenario: Scenario, log: bool, log_dir: Path | None
) -> tuple[Scenario, list[Recorder], Any]:
    """What a run with figures flies: the scenario recording every control step (log.rate at
    the control rate), its recorders, the EnvelopeRecorder last, and, with `log`, its MCAP
    recorder under `log_dir` (default the scenario's) at the file's own log rate (`LoggedAs`,
    with the file's text), also returned (None without a log)."""
    flown = scenario.derive(**{"log.rate": 1.0 / scenario.control_period_s})
    recorders: list[Recorder] = []
    mcap = None
    if log:
        from btsmc.recorders.mcap import McapRecorder, log_file_name

        directory = log_dir if log_dir is not None else scenario.log_dir
        mcap = McapRecorder(
            directory / log_file_name(scenario), compression=scenario.log_compression
        )
        recorders.append(LoggedAs(mcap, scenario.log_substeps, scenario.text))
    recorders.append(EnvelopeRecorder(zoom_s=ZOOM_S))
    return flown, recorders, mcap


def run_paper(
    plant: str | None = None,
    actuation: str | None = None,
    log_dir: Path | None = None,
    log: bool = True,
    figures_dir: Path | None = None,
    duration_s: float | None = None,
    timestep_s: float | None = None,
    on_run: Callable[[PaperRun], None] | None = None,
    progress: Callable[[Scenario], Any] | None = None,
    experiments: Sequence[str] = EXPERIMENTS,
    controllers: Sequence[str] = CONTROLLER_ORDER,
    should_stop: Callable[[], bool] | None = None,
    engine: str = "auto",
) -> list[PaperRun]:
    """Run every experiment with every controller; write the figures when `figures_dir` is set.

    `plant`/`actuation` override the files' (the paper's own setting is analytic/ideal).
    `on_run` is told of each finished run; `progress(scenario)` may return a context manager
    yielding a step-progress callback (the CLI's progress bar), or None. `should_stop` (a
    signal, btsmc/cli/signals.py) ends the current run cleanly and starts no further one.
    `engine`: what flies each run (btsmc.simulate's `engine`).
    """
    from contextlib import nullcontext

    scenarios = load_experiments()
    runs: list[PaperRun] = []
    for name in experiments:
        recordings: dict[str, EnvelopeRecorder] = {}
        for controller in controllers:
            if should_stop is not None and should_stop():
                return runs
            scenario = scenarios[name].with_overrides(plant, actuation, controller)
            scenario = shortened(scenario, duration_s, timestep_s)
            flown, mcap = scenario, None
            extra: list[Recorder] = []
            if figures_dir is not None:  # the figures get every control step, the log its rate
                flown, extra, mcap = figure_run(scenario, log, log_dir)
                recordings[controller] = extra[-1]  # type: ignore[assignment]
            ctx = progress(scenario) if progress is not None else None
            with ctx if ctx is not None else nullcontext() as bar:
                result = simulate(
                    flown,
                    log=(log_dir or True) if log and mcap is None else None,
                    recorders=extra,
                    progress=bar,
                    should_stop=should_stop,
                    engine=engine,
                )
            if mcap is not None and mcap.log.finished_path is not None:
                result.log = str(mcap.log.finished_path)
            run = PaperRun(name, controller, scenario, result)
            runs.append(run)
            if on_run is not None:
                on_run(run)
            if result.status == "interrupted":
                return runs
        if figures_dir is not None:
            from btsmc.figures import experiment_figures

            first = scenarios[name].with_overrides(plant, actuation)
            experiment_figures(
                recordings,
                name,
                figures_dir,
                setting=f"{first.plant}, {first.actuation}",
                zoom_s=ZOOM_S,
                zoom={c: r.zoom for c, r in recordings.items()},
            )
    return runs


# --- tables ------------------------------------------------------------------------------------


def _by_controller(runs: Sequence[PaperRun], experiment: str) -> dict[str, PaperRun]:
    return {r.controller: r for r in runs if r.experiment == experiment}


def _order(by: dict[str, PaperRun]) -> list[str]:
    """The paper's controllers in their order, then any user controller (`--controller-extra`)
    in the order it ran."""
    return [c for c in CONTROLLER_ORDER if c in by] + [c for c in by if c not in CONTROLLER_ORDER]


def _label(controller: str) -> str:
    return CONTROLLER_LABELS.get(controller, controller)


def ratio(ours: float, paper: float) -> float:
    """ours / paper (inf when the paper's value is 0)."""
    return ours / paper if paper else math.inf


def rmse_table(runs: Sequence[PaperRun], experiment: str) -> str:
    """RMSE per channel and controller; for paper-step and paper-sine each cell also holds the
    paper's value (Table 2 or 3) and the ratio ours/paper."""
    by = _by_controller(runs, experiment)
    controllers = _order(by)
    title, paper = PAPER_TABLES.get(experiment, ("", None))
    head = f"RMSE, {experiment}" + (
        f" (paper's {title}: ours [paper, ours/paper])" if title else ""
    )
    rotors = any(by[c].scenario.actuation == "rotors" for c in controllers)
    if rotors:  # the tuning each controller flew (README, On MuJoCo with real rotors)
        head += "; tunings: " + ", ".join(f"{_label(c)} {tuning_of(by[c])}" for c in controllers)
    width = max([30 if paper else 12] + [len(_label(c)) + 2 for c in controllers])
    lines = [
        head,
        f"{'channel':<12}" + "".join(f"{_label(c):>{width}}" for c in controllers),
    ]
    lost = [c for c in controllers if by[c].result.status == "lost"]
    for ch in CHANNELS:
        cells = []
        for c in controllers:
            ours = by[c].result.metrics["rmse"][ch]
            mark = "!" if c in lost else ""  # a lost run's RMSE, up to where it was lost
            if paper and c in paper:  # a user controller has no paper value
                p = paper[c][ch]
                cells.append(f"{mark}{ours:.5f} [{p:.5f}, x{ratio(ours, p):.2f}]".rjust(width))
            else:
                cells.append(f"{mark}{ours:.5f}".rjust(width))
        lines.append(f"{ch + ' [' + CHANNEL_UNITS[ch] + ']':<12}" + "".join(cells))
    if rotors:
        shares = [
            100.0 * by[c].result.metrics["saturation_share"]["any_rotor"] for c in controllers
        ]
        lines.append(f"{'sat. [%]':<12}" + "".join(f"{x:.2f}".rjust(width) for x in shares))
    for c in lost:
        lines.append(f"! {_label(c)} lost: {by[c].result.message}")
    return "\n".join(lines)


def tuning_of(run: PaperRun) -> str:
    """The tuning the run's controller flew: `paper` (Section 4) or `rotors` (ours)."""
    params = run.scenario.controller_params.for_actuation(run.scenario.actuation)
    return str(params.tuning)


def improvement(runs: Sequence[PaperRun], experiment: str, baseline: str) -> float | None:
    """BTSMC's average improvement over `baseline` [%]: the mean over channels of
    (RMSE_baseline - RMSE_BTSMC) / RMSE_baseline, as the paper computes it
    (docs/btsmc.md#paper-tables)."""
    by = _by_controller(runs, experiment)
    if "btsmc" not in by or baseline not in by:
        return None
    ours = by["btsmc"].result.metrics["rmse"]
    ref = by[baseline].result.metrics["rmse"]
    return 100.0 * sum((ref[c] - ours[c]) / ref[c] for c in CHANNELS if ref[c]) / len(CHANNELS)


def rmse_ratios(runs: Sequence[PaperRun], experiment: str, baseline: str) -> dict[str, float]:
    """{channel: RMSE_BTSMC / RMSE_baseline} (inf where the baseline's RMSE is 0); empty when
    either controller did not run."""
    by = _by_controller(runs, experiment)
    if "btsmc" not in by or baseline not in by:
        return {}
    ours = by["btsmc"].result.metrics["rmse"]
    ref = by[baseline].result.metrics["rmse"]
    return {c: ratio(ours[c], ref[c]) for c in CHANNELS}


def ratio_text(r: float) -> str:
    """One RMSE ratio as a reader takes it: 'x0.791 (20.9 % lower)', 'x1.000 (equal)' or
    'x139 worse'."""
    if not math.isfinite(r):
        return "no ratio (baseline RMSE 0)"
    if r > 1.0005:
        return f"×{r:.3g} worse"
    if r < 0.9995:
        return f"×{r:.3g} ({100.0 * (1.0 - r):.1f} % lower)"
    return f"×{r:.3f} (equal)"


def improvement_lines(runs: Sequence[PaperRun], experiment: str) -> list[str]:
    """Per baseline: BTSMC's RMSE over the baseline's per channel, then the paper's average
    improvement (the mean of per-channel percentages) beside the paper's own figure."""
    out = []
    for baseline in ("pid", "smc"):
        ratios_ = rmse_ratios(runs, experiment, baseline)
        if not ratios_:
            continue
        name = CONTROLLER_LABELS[baseline]
        cells = ", ".join(f"{c} {ratio_text(r)}" for c, r in ratios_.items())
        line = f"BTSMC vs {name}, RMSE of BTSMC / {name} per channel: {cells}"
        value = improvement(runs, experiment, baseline)
        paper = PAPER_IMPROVEMENT.get((experiment, baseline))
        if value is not None and paper is not None:
            line += (
                f"; the paper's average of the per-channel improvements {value:+.2f} % "
                f"(paper {paper:+.2f} %)"
            )
        out.append(line)
    return out


def _fmt(value: Any, spec: str) -> str:
    if value is None:
        return "-"
    return format(value, spec)


def further_metrics_table(runs: Sequence[PaperRun], experiment: str) -> str:
    """max |e| [rad or m], overshoot [%], 2 % settling time [s], effort [input² s], chattering
    [input/s], per controller and channel, and the share of samples with a saturated rotor."""
    by = _by_controller(runs, experiment)
    head = (
        f"{'':<14}{'unit':<6}{'input':<14}{'max|e|':>11}{'overshoot[%]':>13}{'settle[s]':>11}"
        f"{'effort[input² s]':>18}{'chatter[input/s]':>18}"
    )
    lines = [f"further metrics, {experiment}", head]
    for c in _order(by):
        m = by[c].result.metrics
        yaw = by[c].scenario.controller_params.for_actuation(by[c].scenario.actuation)
        for ch in CHANNELS:
            lines.append(
                f"{_label(c) + ' ' + ch:<14}{CHANNEL_UNITS[ch]:<6}"
                f"{input_label(ch, str(getattr(yaw.yaw_convention, 'value', 'torque'))):<14}"
                f"{_fmt(m['max_abs_error'][ch], '.4g'):>11}"
                f"{_fmt(m['overshoot'].get(ch), '.3g'):>13}"
                f"{_fmt(m['settling_time'].get(ch), '.3g'):>11}"
                f"{_fmt(m['control_effort'][ch], '.4g'):>18}"
                f"{_fmt(m['chattering'][ch], '.4g'):>18}"
            )
        share = m["saturation_share"]["any_rotor"]
        status = by[c].result.status
        lines.append(
            f"{_label(c) + ' rotors':<14} saturated {100.0 * share:.1f} % of the time"
            + (f"; run {status}: {by[c].result.message}" if status != "ok" else "")
        )
    return "\n".join(lines)


def report(runs: Sequence[PaperRun]) -> str:
    """The whole text report: for each experiment its RMSE table (with the paper's Tables 2-3),
    the improvement lines and the further metrics."""
    blocks = []
    experiments = [e for e in EXPERIMENTS if any(r.experiment == e for r in runs)]
    if runs:
        s = runs[0].scenario
        blocks.append(
            f"btsmc paper: plant={s.plant} actuation={s.actuation} duration={s.duration_s:g} s "
            f"timestep={s.timestep_s:g} s"
        )
    for e in experiments:
        blocks.append(rmse_table(runs, e))
        lines = improvement_lines(runs, e)
        if lines:
            blocks.append("\n".join(lines))
        blocks.append(further_metrics_table(runs, e))
    return "\n\n".join(blocks)


def ratios(runs: Sequence[PaperRun]) -> dict[str, dict[str, dict[str, float]]]:
    """{experiment: {controller: {channel: ours/paper}}} for paper-step and paper-sine."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for e, (_, paper) in PAPER_TABLES.items():
        by = _by_controller(runs, e)
        out[e] = {
            c: {ch: ratio(by[c].result.metrics["rmse"][ch], paper[c][ch]) for ch in CHANNELS}
            for c in CONTROLLER_ORDER
            if c in by
        }
    return out
