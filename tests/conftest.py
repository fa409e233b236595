"""Shared fixtures: the bundled vehicle. The helpers the tests import are in tests/helpers.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from btsmc.vehicle import DEFAULT_MODEL, Vehicle, load_vehicle
from tests.helpers import AGREEMENT_SINE


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return load_vehicle(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def agreement_sine_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The plants' agreement sine scenario (`AGREEMENT_SINE`), written once per module."""
    path = tmp_path_factory.mktemp("agreement") / "sine.yaml"
    path.write_text(AGREEMENT_SINE)
    return path
