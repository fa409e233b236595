"""The sweep's own record in its output directory, so that nothing finished is lost.

- `results.jsonl`: one JSON object per finished case (its row, `case` first), appended and
  flushed to disk (fsync) as the case finishes, in completion order. A `kill -9` of the sweep
  loses at most the line being written; a truncated last line is ignored when read.
- `sweep.json`: which sweep the results belong to (name, file, number of cases, and a SHA-256
  fingerprint of every case's scenario, vehicle and parameters), written before any case runs.

`btsmc sweep FILE --resume` reads both: it refuses results of another sweep (the fingerprint
differs) and runs only the cases missing from `results.jsonl`. A row read back is the row that
was written (JSON keeps key order, and Python's floats round-trip exactly), so the table is the
one a clean run writes.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import IO, Any

from btsmc.errors import InputError
from btsmc.sweep.cases import Sweep

RESULTS_FILE = "results.jsonl"
STATE_FILE = "sweep.json"


class ResumeError(InputError):
    """`--resume` of results that belong to another sweep (bad input: one line, exit 2)."""


def fingerprint(sweep: Sweep) -> str:
    """SHA-256 of every case as it will run (scenario mapping, vehicle, parameters, model)."""
    h = hashlib.sha256()
    h.update(json.dumps({"sweep": sweep.name, "cases": len(sweep.tasks)}).encode())
    for t in sweep.tasks:
        case = [t.case, t.scenario_data, t.vehicle, t.values, t.controller_model, t.base_path]
        h.update(json.dumps(case, sort_keys=True, default=repr).encode())
        h.update(b"\n")
    return h.hexdigest()


def read_results(path: Path) -> dict[int, dict[str, Any]]:
    """The rows in a results file by case id; a line cut short (a kill mid-write) is skipped."""
    rows: dict[int, dict[str, Any]] = {}
    if not path.is_file():
        return rows
    with path.open("rb") as f:
        for raw in f:
            if not raw.endswith(b"\n"):
                break  # the last line, cut short
            try:
                row = json.loads(raw)
            except ValueError:
                continue
            if isinstance(row, dict) and isinstance(row.get("case"), int):
                rows[row["case"]] = row
    return rows


class Results:
    """The append-only results file of one output directory, opened for one run."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.path = out / RESULTS_FILE
        self.state = out / STATE_FILE
        self._file: IO[bytes] | None = None

    def start(self, sweep: Sweep, resume: bool) -> dict[int, dict[str, Any]]:
        """Open for this run and return the rows already finished (none unless `resume`).

        Without `resume` any earlier results are discarded. With it, results of a different
        sweep raise ResumeError; no state at all means nothing finished (every case runs)."""
        self.out.mkdir(parents=True, exist_ok=True)
        mark = fingerprint(sweep)
        done: dict[int, dict[str, Any]] = {}
        if resume and self.state.is_file():
            try:
                stored = json.loads(self.state.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                stored = {}
            if not isinstance(stored, dict) or stored.get("fingerprint") != mark:
                was = stored if isinstance(stored, dict) else {}
                raise ResumeError(
                    str(sweep.path),
                    f"{self.state} records another sweep ({was.get('file', '?')}, "
                    f"{was.get('cases', '?')} cases): the sweep or its base scenario has changed "
                    "since; run without --resume to start again, or use another --out",
                    field="--resume",
                )
            done = {c: r for c, r in read_results(self.path).items() if c < len(sweep.tasks)}
        state = {
            "sweep": sweep.name,
            "file": str(sweep.path),
            "cases": len(sweep.tasks),
            "fingerprint": mark,
        }
        _write_atomic(self.state, json.dumps(state, indent=1) + "\n")
        # rewrite the kept lines (dropping a cut-short one), then append from there
        body = b"".join(_line(r) for r in done.values())
        _write_atomic(self.path, body.decode())
        self._file = self.path.open("ab")
        return done

    def append(self, row: dict[str, Any]) -> None:
        """Write one finished case's row and flush it to disk."""
        assert self._file is not None, "start() first"
        self._file.write(_line(row))
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def _line(row: dict[str, Any]) -> bytes:
    return (json.dumps(row, separators=(",", ":"), default=str) + "\n").encode()


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
