"""`btsmc recover`: a run killed with SIGKILL leaves a .partial that rebuilds into an indexed log."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader

from btsmc.logread import read_log
from btsmc.report import report_log, report_run
from tests.helpers import flushed_messages, run_cli, start_long_run


def test_kill_9_file_is_recovered(tmp_path: Path) -> None:
    proc, logs = start_long_run(
        tmp_path, "killed", stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        deadline = time.monotonic() + 120
        size = 0
        # a few flushed chunks on disk, watched by the file's size: parsing the growing file at
        # every look takes longer than the rest of a fast run
        while size < 8_000_000:
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.2)
            partials = list(logs.glob("*.mcap.partial"))
            size = partials[0].stat().st_size if partials else 0
    finally:
        proc.kill()  # SIGKILL: no handler, no close, no rename
        proc.wait()
    assert proc.returncode == -9
    (partial,) = logs.glob("*.mcap.partial")
    flushed = flushed_messages(partial)  # every message on disk at the kill
    assert flushed >= 20_000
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
