"""What a valid, closed MCAP log of a run is, for the tests of failed and interrupted runs."""

from __future__ import annotations

import json
from pathlib import Path

from mcap.reader import make_reader

from btsmc.logread import LoggedRun, read_log


def assert_closed_log(path: Path | str) -> LoggedRun:
    """`path` is a finished MCAP file: no .partial beside it, a summary section with statistics
    and chunk indexes that agree with the messages, and a btsmc run summary record."""
    path = Path(path)
    assert path.is_file(), f"no log at {path}"
    assert path.suffix == ".mcap"
    assert not path.with_name(path.name + ".partial").exists()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "no summary section: the file was not closed"
        assert summary.statistics is not None
        counted = sum(1 for _ in reader.iter_messages())
        assert counted == summary.statistics.message_count
        if counted:
            assert summary.chunk_indexes, "no chunk index"
    run = read_log(path)
    assert run.summary is not None, "no btsmc.summary record"
    if not counted:  # only a run a signal cut before its first step may be empty
        assert run.run_summary is not None
        assert (run.run_summary.status, run.run_summary.steps) == ("interrupted", 0)
    return run


def json_lines(stdout: str) -> list[dict]:
    """The `--json` objects on stdout, one per line (every line must be one)."""
    return [json.loads(line) for line in stdout.splitlines()]
