"""A sweep's cases keep and vary controller parameters by the names a file writes them with."""

from __future__ import annotations

from pathlib import Path

from btsmc.paper import SCENARIO_DIR
from btsmc.sweep import load_sweep


def test_lambda_is_kept_from_the_base_and_can_be_swept(tmp_path: Path) -> None:
    """BTSMC's `lambda` (the Python field `lam`) survives into every case and is a sweep key."""
    base = tmp_path / "base.yaml"
    text = (SCENARIO_DIR / "paper_step.yaml").read_text()
    base.write_text(text.replace("  type: btsmc\n", "  type: btsmc\n  params: {lambda: 3.5}\n"))
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "version: 1\nname: lam\nbase: base.yaml\n"
        "grid:\n  controller.params.beta: [0.3, 0.4]\n  controller.params.lambda.z: [2.0, 3.0]\n"
    )
    loaded = load_sweep(sweep)
    assert len(loaded.tasks) == 4
    seen = set()
    for task in loaded.tasks:
        params = task.scenario_data["controller"]["params"]
        lam = params["lambda"]
        assert lam["phi"] == 3.5  # the base's value, kept
        seen.add(lam["z"])
    assert seen == {2.0, 3.0}
