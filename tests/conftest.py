"""Shared fixtures: the bundled vehicle. The helpers the tests import are in tests/helpers.py."""

from __future__ import annotations

import pytest

from btsmc.vehicle import DEFAULT_MODEL, Vehicle, load_vehicle
from tests.helpers import ROOT, run_cli

__all__ = ["ROOT", "run_cli"]  # still imported from here by tests being edited elsewhere


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return load_vehicle(DEFAULT_MODEL)
