"""`btsmc recover`: a run killed with SIGKILL leaves a .partial that rebuilds into an indexed log."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader

from btsmc.logread import read_log
from btsmc.report import report_log, report_run
from tests.helpers import ROOT, run_cli, write_scenario


def _flushed_messages(path: Path) -> int:
    """Messages a reader can get from the file as it is now (complete chunks only)."""
    count = 0
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                count += isinstance(record, Message)
        except Exception:
            pass
    return count


def test_kill_9_file_is_recovered(tmp_path: Path) -> None:
    scenario = write_scenario(tmp_path, name="killed", duration=600.0, timestep=0.001)
    logs = tmp_path / "logs"
    proc = subprocess.Popen(
        [sys.executable, "-m", "btsmc", "run", str(scenario), "--log-dir", str(logs), "--json"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        flushed = 0
        while flushed < 20_000:  # a few flushed chunks on disk
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.2)
            partials = list(logs.glob("*.mcap.partial"))
            flushed = _flushed_messages(partials[0]) if partials else 0
    finally:
        proc.kill()  # SIGKILL: no handler, no close, no rename
        proc.wait()
    assert proc.returncode == -9
    (partial,) = logs.glob("*.mcap.partial")
    assert not list(logs.glob("*.mcap"))
    with open(partial, "rb") as f, pytest.raises(McapError):  # no footer: not indexed
        make_reader(f).get_summary()

    done = run_cli("recover", str(partial), "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    recovered = Path(out["output"])
    assert recovered == partial.with_name(partial.name.removesuffix(".partial"))
    assert out["messages"] >= flushed  # nothing that was flushed before the kill is lost
    with open(recovered, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes
        names = [m.name for m in reader.iter_metadata()]
    assert names[0] == "btsmc.run" and "btsmc.recovered" in names
    run = read_log(recovered)
    assert run.summary is None
    n = run.data.n
    assert n > 5000
    assert np.array_equal(run.log_times["tracking"], np.arange(n) * 1_000_000)  # no gap
    assert abs(run.counts["/quad/diagnostics"] - n) <= 1  # a chunk may end between topics
    report = report_run(run, figures=False)
    assert report.matches_run is None and report.samples == n
    assert report.metrics["max_abs_error"]["phi"] == 0.18
    streamed = report_log(recovered, out_dir=tmp_path / "fig")  # one pass, figures too
    assert streamed.samples == n and streamed.metrics == report.metrics
    assert len(streamed.figures) == 4


def test_recover_refuses_bad_input(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mcap.partial"
    junk.write_text("not an mcap file\n")
    done = run_cli("recover", str(junk))
    assert done.returncode == 2
    assert done.stderr.strip() == f"{junk}: FILE: not an MCAP file (no MCAP magic at its start)"
    missing = run_cli("recover", str(tmp_path / "none.mcap.partial"))
    assert missing.returncode == 2 and "no such file" in missing.stderr


def test_samples_reach_the_disk_within_a_second_of_wall_time(tmp_path: Path) -> None:
    """A slow run's samples are in complete chunks on disk before the file is closed."""
    from btsmc.mixer import MixerOutput
    from btsmc.recorders.base import RunInfo, RunSummary, Sample
    from btsmc.recorders.mcap import FLUSH_INTERVAL_S, McapRecorder, partial_path
    from btsmc.state import Disturbance, Reference, State

    info = RunInfo("slow", "mujoco", "rotors", "pid", 0, 1.0, 1e-3, 1e-3, 1e-3, 1000, ("phi.i",))
    recorder = McapRecorder(tmp_path / "slow.mcap")
    recorder.start(info)
    state = State(0.0, *(0.1,) * 8, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0),
                  (0.0, 0.0, 0.0), (34.0,) * 4)  # fmt: skip
    ref = Reference((0.1,) * 4, (0.0,) * 4, (0.0,) * 4)
    mix = MixerOutput((1.0,) * 4, (1.0,) * 4, (1.0,) * 4, (False,) * 4, (0.0,) * 4)
    for n in range(30):
        recorder.record(Sample(n * 1e-3, state, ref, (1.0,) * 4, mix, Disturbance((0.0,) * 3, 0.0), [0.5]))  # fmt: skip
        if n == 19:
            time.sleep(FLUSH_INTERVAL_S + 0.1)  # the next clock check (sample 20) flushes
    on_disk = _flushed_messages(partial_path(recorder.path))
    recorder.close(RunSummary("ok", 30, 1.0, {}))
    assert on_disk >= 2 * 20  # tracking and diagnostics of the first 20 samples at least
