"""The Foxglove / Lichtblick layout for a `btsmc compare` log: foxglove/layout.json, doubled.

A compare log holds two runs under topic prefixes ('/mujoco/quad/tracking', '/analytic/...';
frames 'mujoco/base_link', ...; btsmc/compare/log.py). This module derives
foxglove/compare-layout.json from the single-run layout: every plot series appears once per
plant (labelled by plant; the reference only once), and the 3-D panel shows both vehicles,
following the MuJoCo one. Regenerate with `python -m btsmc.compare.layout` after the single-run
layout changes.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

from btsmc.data import data_root

SINGLE_LAYOUT = data_root() / "foxglove" / "layout.json"
COMPARE_LAYOUT = data_root() / "foxglove" / "compare-layout.json"
PREFIXES = ("/mujoco", "/analytic")


def _shade(colour: str, factor: float) -> str:
    """`colour` (#rrggbb) scaled towards black by `factor` (1 keeps it)."""
    if not (colour.startswith("#") and len(colour) == 7):
        return colour
    rgb = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{max(0, min(255, round(c * factor))):02x}" for c in rgb)


def compare_layout(single: dict[str, Any], prefixes: tuple[str, ...] = PREFIXES) -> dict[str, Any]:
    """The compare layout built from a single-run classic layout."""
    out = copy.deepcopy(single)
    plants = [p.strip("/") for p in prefixes]
    for pid, cfg in out["configById"].items():
        if pid.startswith("Plot!"):
            paths = []
            for path in cfg["paths"]:
                if path["value"].endswith(".reference"):
                    paths.append({**path, "value": prefixes[0] + path["value"]})
                    continue
                for k, (prefix, plant) in enumerate(zip(prefixes, plants, strict=True)):
                    paths.append(
                        {
                            **path,
                            "value": prefix + path["value"],
                            "label": f"{plant}: {path.get('label', '')}".strip(),
                            "color": _shade(path.get("color", "#4e98e2"), 1.0 - 0.45 * k),
                        }
                    )
            cfg["paths"] = paths
            title = cfg.get("foxglovePanelTitle")
            if title:
                cfg["foxglovePanelTitle"] = f"{title} ({' vs '.join(plants)})"
        elif pid.startswith("3D!"):
            topics = cfg.get("topics", {})
            cfg["topics"] = {
                prefix + topic: settings
                for topic, settings in topics.items()
                for prefix in prefixes
            }
            if cfg.get("followTf"):
                cfg["followTf"] = f"{plants[0]}/{cfg['followTf']}"
    return out


def write_compare_layout(source: Path = SINGLE_LAYOUT, target: Path = COMPARE_LAYOUT) -> Path:
    single = json.loads(source.read_text(encoding="utf-8"))
    target.write_text(
        json.dumps(compare_layout(single), indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    return target


if __name__ == "__main__":
    print(write_compare_layout())
