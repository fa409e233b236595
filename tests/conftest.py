"""Shared fixtures: the bundled vehicle, scenario files written to a temp dir, the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from btsmc.vehicle import DEFAULT_MODEL, Vehicle, load_vehicle

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return load_vehicle(DEFAULT_MODEL)


def run_cli(
    *args: str, cwd: Path | None = None, timeout: float = 300
) -> subprocess.CompletedProcess:
    """Run `python -m btsmc ARGS` in a subprocess, as a user would."""
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    return subprocess.run(
        [sys.executable, "-m", "btsmc", *args],
        cwd=cwd or ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


SCENARIO_TEMPLATE = """\
version: 1
name: {name}
duration: {duration}
timestep: {timestep}
plant: {plant}
actuation: {actuation}
controller:
  type: {controller}
references:
  phi:   {{type: step, value: 0.18}}
  theta: {{type: step, value: 0.10}}
  psi:   {{type: step, value: 0.15}}
  z:     {{type: step, value: 0.02}}
"""


def write_scenario(tmp: Path, **kw: object) -> Path:
    """A step scenario file (the paper's step references) with the given overrides."""
    values = dict(
        name="test-step",
        duration=3.0,
        timestep=0.001,
        plant="mujoco",
        actuation="rotors",
        controller="pid",
    )
    values.update(kw)
    path = tmp / f"{values['name']}.yaml"
    path.write_text(SCENARIO_TEMPLATE.format(**values))
    return path
