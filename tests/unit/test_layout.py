"""foxglove/layout.json: a classic exported layout whose every plot path resolves on a real log."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from btsmc import CHANNELS
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import ROOT, btsmc_scenario, first_messages, plot_paths, resolve_plot_path

LAYOUT = ROOT / "foxglove" / "layout.json"


@pytest.fixture(scope="module")
def layout() -> dict:
    return json.loads(LAYOUT.read_text(encoding="utf-8"))


def _panel_ids(node: object) -> list[str]:
    """Every panel id in a mosaic tree (a panel id, or {first, second, direction})."""
    if isinstance(node, str):
        return [node]
    assert isinstance(node, dict) and node["direction"] in ("row", "column")
    return _panel_ids(node["first"]) + _panel_ids(node["second"])


def _all_panels(layout: dict) -> list[str]:
    ids = _panel_ids(layout["layout"])
    for pid in list(ids):
        if pid.startswith("Tab!"):
            for tab in layout["configById"][pid]["tabs"]:
                ids += _panel_ids(tab["layout"])
    return ids


def test_classic_layout_format(layout: dict) -> None:
    assert set(layout) >= {"configById", "layout", "globalVariables", "userNodes"}
    panels = _all_panels(layout)
    assert sorted(panels) == sorted(layout["configById"])  # every panel placed, none dangling
    assert all(re.fullmatch(r"[A-Za-z0-9 ]+![A-Za-z0-9]+", p) for p in panels)
    three_d = [cfg for pid, cfg in layout["configById"].items() if pid.startswith("3D!")]
    assert len(three_d) == 1 and three_d[0]["followTf"] == "base_link"
    assert three_d[0]["topics"]["/quad/scene"]["visible"] is True


def test_layout_plots_tracking_diagnostics_and_inputs(layout: dict) -> None:
    paths = set(plot_paths(layout))
    for a in "xyz":  # a position path's x, y, z against their references
        assert {f"/quad/position.reference.{a}", f"/quad/position.state.{a}"} <= paths
    for c in CHANNELS:
        assert {f"/quad/tracking.{c}.reference", f"/quad/tracking.{c}.state"} <= paths
        assert f"/quad/tracking.{c}.error" in paths
        assert f"/quad/diagnostics.{c}.surface" in paths
        assert f"/quad/diagnostics.{c}.switching_gain" in paths
    for i in range(1, 5):
        assert {f"/quad/tracking.u_cmd.u{i}", f"/quad/tracking.u_real.u{i}"} <= paths
        assert f"/quad/tracking.rotor_speed.w{i}" in paths
    for cfg in layout["configById"].values():  # reference against state share a plot
        values = [p["value"] for p in cfg.get("paths", [])]
        if any(v.endswith(".reference") for v in values):
            assert any(v.endswith(".state") for v in values)


def test_every_plot_path_resolves_against_a_real_log(layout: dict, tmp_path: Path) -> None:
    """Write a BTSMC log on MuJoCo (with sensors, for /quad/estimate and /quad/imu, and wind,
    for /quad/wind), decode each topic's first message with the mcap library's ROS 1 decoder,
    and follow every plot path of the layout down to a number."""
    path = btsmc_scenario(tmp_path, duration=0.15)
    with path.open("a", encoding="utf-8") as f:  # with sensors: /quad/estimate and /quad/imu
        f.write("sensors: {imu: {}, altimeter: {}, heading: {}}\n")
    windy = load_scenario(path).derive(wind={"mean": [3.0, 0.0, 0.0]})
    result = simulate(windy, log=tmp_path)
    first = first_messages(result.log)
    # /quad/position is written only by a run that flies a position path: its own log
    path_run = load_scenario(ROOT / "scenarios" / "rotors_figure8.yaml").derive(
        duration=0.05, timestep=0.001, plant="analytic"
    )
    first.update(first_messages(simulate(path_run, log=tmp_path).log))
    assert "/quad/position" not in first_messages(result.log)  # a default run has none
    paths = plot_paths(layout)
    assert len(paths) == 60
    for c in CHANNELS:  # truth against estimate share a plot
        assert {f"/quad/tracking.{c}.state", f"/quad/estimate.{c}.state"} <= set(paths)
    for path in paths:
        value = resolve_plot_path(first, path)
        assert isinstance(value, float | bool), f"{path}: not a number ({type(value).__name__})"
