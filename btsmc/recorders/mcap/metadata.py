"""The two metadata records of a run, written by the recorder and read back by the readers.

`btsmc.run`, at the start: the scenario text, the resolved controller and vehicle parameters,
the versions of btsmc, MuJoCo, Python and the SDK, the git commit when known, the wall-clock
start, the seed, the run's timing, the diagnostic names and the run's topics.
`btsmc.summary`, at the end: the status, exit code, steps, samples logged, wall time and the
metrics as JSON. Both carry `prefix`, the run's topic prefix ('' for a single run). Every value
is a string (MCAP metadata is a string map); numbers are their `repr`, lists and dicts JSON.
"""

from __future__ import annotations

import functools
import json
import platform
import subprocess
from datetime import UTC, datetime
from importlib import metadata as importlib_metadata
from typing import Any

from btsmc import __version__
from btsmc.recorders.base import RunInfo, RunSummary
from btsmc.recorders.mcap.topics import run_topics
from btsmc.vehicle import PROJECT_ROOT

RUN_METADATA = "btsmc.run"
SUMMARY_METADATA = "btsmc.summary"


@functools.cache
def git_commit() -> str:
    """The project's git commit (HEAD), or '' when it is not a checkout; local edits not noted."""
    try:
        out = subprocess.run(
            ["git", "-C", str(PROJECT_ROOT), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.stdout.strip() if out.returncode == 0 else ""


@functools.cache
def _version(dist: str) -> str:
    try:
        return importlib_metadata.version(dist)
    except importlib_metadata.PackageNotFoundError:
        return ""


def _json(value: Any) -> str:
    return json.dumps(value, default=str, allow_nan=True)


def run_metadata(
    info: RunInfo, prefix: str, frame_prefix: str, wall_start: datetime
) -> dict[str, str]:
    """The `btsmc.run` record of a run under `prefix`."""
    return {
        "prefix": prefix,
        "scenario": info.scenario,
        "plant": info.plant,
        "actuation": info.actuation,
        "controller": info.controller,
        "seed": str(info.seed),
        "duration_s": repr(info.duration_s),
        "timestep_s": repr(info.timestep_s),
        "control_period_s": repr(info.control_period_s),
        "sample_period_s": repr(info.sample_period_s),
        "n_samples": str(info.n_samples),
        "diagnostic_names": _json(list(info.diagnostic_names)),
        "scenario_text": info.scenario_text,
        "scenario_path": info.scenario_path or "",
        "controller_params": _json(info.controller_params),
        "vehicle": _json(info.vehicle),
        "btsmc_version": __version__,
        "mujoco_version": _version("mujoco"),
        "python_version": platform.python_version(),
        "foxglove_sdk_version": _version("foxglove-sdk"),
        "git_commit": git_commit(),
        "wall_clock_start": wall_start.isoformat(),
        "frame_prefix": frame_prefix,
        "topics": _json(
            run_topics(
                prefix,
                bool(info.diagnostic_names),
                info.sensing,
                info.wind,
                bool(info.position_path),
            )
        ),
        "engine": info.engine,
    }


def summary_metadata(summary: RunSummary, prefix: str, samples_logged: int) -> dict[str, str]:
    """The `btsmc.summary` record of a run under `prefix`."""
    return {
        "prefix": prefix,
        "status": summary.status,
        "exit_code": str(summary.exit_code),
        "steps": str(summary.steps),
        "samples_logged": str(samples_logged),
        "wall_s": repr(summary.wall_s),
        "message": summary.message,
        "metrics": _json(summary.metrics),
        "wall_clock_end": datetime.now(UTC).isoformat(),
    }


def run_info(run: dict[str, str], n_samples: int) -> RunInfo:
    """The RunInfo of a `btsmc.run` record, with the number of samples the log holds."""
    return RunInfo(
        scenario=run["scenario"],
        plant=run["plant"],
        actuation=run["actuation"],
        controller=run["controller"],
        seed=int(run["seed"]),
        duration_s=float(run["duration_s"]),
        timestep_s=float(run["timestep_s"]),
        control_period_s=float(run["control_period_s"]),
        sample_period_s=float(run["sample_period_s"]),
        n_samples=n_samples,
        diagnostic_names=tuple(json.loads(run["diagnostic_names"])),
        scenario_text=run.get("scenario_text", ""),
        scenario_path=run.get("scenario_path") or None,
        controller_params=json.loads(run.get("controller_params", "{}")),
        vehicle=json.loads(run.get("vehicle", "{}")),
    )


def run_summary(summary: dict[str, str] | None) -> RunSummary | None:
    """The RunSummary of a `btsmc.summary` record (None for none)."""
    if summary is None:
        return None
    return RunSummary(
        status=summary["status"],
        steps=int(summary["steps"]),
        wall_s=float(summary["wall_s"]),
        metrics=json.loads(summary["metrics"]),
        message=summary.get("message", ""),
        exit_code=int(summary.get("exit_code", "0")),
    )
