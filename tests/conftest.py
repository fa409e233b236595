"""Shared fixtures: the bundled vehicle. The helpers the tests import are in tests/helpers.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from btsmc.vehicle import DEFAULT_MODEL, Vehicle, load_vehicle
from tests.helpers import AGREEMENT_SINE, ROOT, run_cli

__all__ = ["ROOT", "run_cli"]  # still imported from here by tests being edited elsewhere


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return load_vehicle(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def agreement_sine_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The plants' agreement sine scenario (`AGREEMENT_SINE`), written once per module."""
    path = tmp_path_factory.mktemp("agreement") / "sine.yaml"
    path.write_text(AGREEMENT_SINE)
    return path


SLOW_ELSEWHERE = {
    "tests/unit/test_sweep.py": (
        "test_same_file_gives_the_same_table_whatever_the_workers",
        "test_json_lines_and_per_case_mcap",
    ),
    "tests/integration/test_sweep_recovery.py": (
        "test_resume_after_a_killed_sweep_writes_the_clean_table",
        "test_a_killed_pool_worker_costs_nothing",
        "test_resume_of_a_changed_sweep_is_refused",
        "test_a_case_that_kills_its_worker_every_time_becomes_an_error_row",
    ),
    "tests/integration/test_sweep_dask.py": (
        "test_local_cluster_listens_on_loopback_and_survives_a_killed_worker",
        "test_cluster_address_gives_the_pool_table",
    ),
}
"""Slow tests (more than ~5 s alone) in files being edited on another branch, marked from here
until `@pytest.mark.slow` can be written on them; the other slow tests carry the decorator."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        path = item.path.relative_to(ROOT).as_posix()
        if item.originalname in SLOW_ELSEWHERE.get(path, ()):
            item.add_marker(pytest.mark.slow)
