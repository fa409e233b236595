"""`btsmc report`: metrics and figures from logs alone equal what the run printed.

The report reads a log in one pass (btsmc/recorders/mcap/stream.py) and draws from a bounded
envelope (btsmc/recorders/minmax.py); these tests hold its numbers to the run's own summary
and to the full-array reader, on real runs and real MCAP files.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from btsmc.cli.report import describe as describe_report
from btsmc.cli.run import describe
from btsmc.logread import read_log
from btsmc.recorders.mcap.stream import LogStream
from btsmc.recorders.minmax import MinMaxEnvelope
from btsmc.report import ZOOM_S, replay_log, report_log, report_run
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import btsmc_scenario, every_step_log, write_scenario


def test_report_equals_btsmc_on_mujoco(tmp_path: Path) -> None:
    scenario = load_scenario(every_step_log(btsmc_scenario(tmp_path, duration=0.3)))
    result = simulate(scenario, log=tmp_path / "logs")
    report = report_log(result.log, figures=True, out_dir=tmp_path / "fig")
    assert report.metrics == result.metrics and report.matches_run is True
    assert report_run(read_log(result.log), figures=False).metrics == result.metrics
    assert report.controller == "btsmc" and report.samples == 3000
    assert any(f.endswith("_surface.png") for f in report.figures)
    assert describe(result).splitlines()[1:6] == describe_report(report).splitlines()[1:6]


def test_report_keeps_the_runs_overrides(tmp_path: Path) -> None:
    """A run with --plant analytic --controller smc over a mujoco/pid file reports as it ran."""
    scenario = load_scenario(write_scenario(tmp_path, name="over", duration=0.5))
    scenario = scenario.with_overrides(plant="analytic", controller="smc")
    result = simulate(scenario, log=tmp_path / "logs")
    report = report_run(read_log(result.log), figures=False)
    assert (report.plant, report.controller) == ("analytic", "smc")
    assert report.metrics == result.metrics


def test_report_of_a_lower_log_rate_says_so(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, name="slow", duration=0.5, timestep=0.001)
    path.write_text(path.read_text() + "log:\n  rate: 200\n")
    result = simulate(load_scenario(path), log=tmp_path / "logs")
    report = report_run(read_log(result.log), figures=False)
    assert report.samples == 100 and not report.every_control_step
    assert "every 5 control steps" in report.note
    assert report.matches_run is False
    assert "no, as expected of a log thinned by log.rate" in describe_report(report)


@pytest.fixture(scope="module")
def long_run(tmp_path_factory: pytest.TempPathFactory):
    """4 s of BTSMC on the analytic plant at 5e-4 s: 8000 samples with diagnostics, more than
    one batch of the stream and more than the envelope's points."""
    tmp = tmp_path_factory.mktemp("long_log")
    path = write_scenario(tmp, name="long", duration=4.0, timestep=0.0005, plant="analytic",
                          actuation="ideal", controller="btsmc")  # fmt: skip
    result = simulate(load_scenario(every_step_log(path)), log=tmp / "logs")
    assert result.status == "ok"
    return result, Path(result.log)


def test_streamed_metrics_equal_the_runs_summary_exactly(long_run) -> None:
    result, log = long_run
    report = report_log(log, figures=False)
    assert report.samples == 8000
    assert report.metrics == result.metrics == read_log(log).summary_metrics
    assert report.matches_run is True
    assert report_run(read_log(log), figures=False).metrics == report.metrics


def test_stream_batches_are_the_full_readers_rows(long_run) -> None:
    """Batch by batch, the stream yields exactly the rows and times `read_log` holds."""
    _, log = long_run
    full = read_log(log)
    with LogStream(log) as stream:
        assert stream.header.info.n_samples == 8000 == full.info.n_samples
        batches = list(stream.batches(("tracking", "diagnostics"), batch_size=999))
    assert max(len(b.rows) for b in batches) == 999
    for name in ("tracking", "diagnostics"):
        mine = [b for b in batches if b.topic == name]
        rows = np.concatenate([b.rows for b in mine])
        assert rows.tobytes() == full.topics[name].tobytes()
        assert np.array_equal(np.concatenate([b.log_times_ns for b in mine]), full.log_times[name])
    t = np.concatenate([b.t for b in batches if b.topic == "tracking"])
    assert t.tobytes() == full.data.t.tobytes()


def test_figure_data_is_a_bounded_envelope_of_every_sample(long_run, tmp_path: Path) -> None:
    """The figures' copy holds at most max_points points per series, spans the run, and keeps
    every series' true extremes; the zoom copy spans the first ZOOM_S only."""
    _, log = long_run
    full = read_log(log).data
    _, replay = replay_log(log, max_points=500)
    whole, zoom = replay.recording(replay.whole), replay.recording(replay.zoom)
    assert 400 < len(whole.t) <= 500 and whole.x.shape == whole.u_real.shape == (len(whole.t), 4)
    assert 0 < len(whole.diagnostics_t) <= 500
    assert whole.diagnostics.shape == (len(whole.diagnostics_t), len(full.diagnostic_names))
    assert (whole.t[0], whole.t[-1]) == (full.t[0], full.t[-1])
    assert np.all(np.diff(whole.t) >= 0)
    for name in ("x", "ref", "u_cmd", "u_real", "omega"):
        mine, every = getattr(whole, name), getattr(full, name)
        assert np.array_equal(mine.max(axis=0), every.max(axis=0)), name
        assert np.array_equal(mine.min(axis=0), every.min(axis=0)), name
    assert np.array_equal(whole.diagnostics.max(axis=0), full.diagnostics.max(axis=0))
    in_zoom = full.t <= ZOOM_S
    assert len(zoom.t) <= 500 and zoom.t[-1] == full.t[in_zoom][-1]
    assert np.array_equal(zoom.x.max(axis=0), full.x[in_zoom].max(axis=0))
    report = report_log(log, out_dir=tmp_path, max_points=500)
    assert [Path(f).name.removeprefix(log.stem) for f in report.figures] == [
        "_tracking.png", "_error.png", "_input.png", "_tracking_zoom.png", "_surface.png"
    ]  # fmt: skip


def test_envelope_keeps_each_buckets_extremes_in_order() -> None:
    rng = np.random.default_rng(7)
    n = 10_001
    t = np.arange(n) * 0.1
    values = rng.normal(size=(n, 3))
    for expected in (0, n):
        env = MinMaxEnvelope(3, max_points=100, expected=expected)
        start = 0
        for size in itertools.cycle((1, 7, 300, 2000, 33)):  # batches that cut buckets
            env.add(t[start : start + size], values[start : start + size])
            start += size
            if start >= n:
                break
        pt, pv = env.points()
        w = env.width
        assert env.count == n and len(pt) <= 100 and len(pt) == 2 * math.ceil(n / w)
        for b in range(len(pt) // 2):
            seg = values[b * w : (b + 1) * w]
            assert (pt[2 * b], pt[2 * b + 1]) == (t[b * w], t[min(n, (b + 1) * w) - 1])
            for k in range(3):
                lo, hi = seg[:, k].min(), seg[:, k].max()
                first = (lo, hi) if seg[:, k].argmin() <= seg[:, k].argmax() else (hi, lo)
                assert (pv[2 * b, k], pv[2 * b + 1, k]) == first
    small = MinMaxEnvelope(3, max_points=100)
    small.add(t[:40], values[:40])
    st, sv = small.points()
    assert np.array_equal(st, t[:40]) and np.array_equal(sv, values[:40])
