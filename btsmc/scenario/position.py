"""The scenario format with a position path: `references.position` and `position_controller`
(docs/scenarios.md#position).

A file whose `references` holds `position` (or that has a `position_controller` block) is
validated by `PositionScenarioSpec`: its references are the path and `psi`, as phi, theta and z
come from the position loop; every other file by `ScenarioSpec`, exactly as before.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from btsmc.errors import STRICT
from btsmc.position.spec import PositionControllerSpec
from btsmc.scenario.spec import ReferenceSpec, ScenarioSpec
from btsmc.trajectories.spec import PositionSpec

OUTER_CHANNELS = ("phi", "theta", "z")
"""the inner references the position loop sets (a file with a position path gives none of them)"""


class PositionReferences(BaseModel):
    """`references` with a position path: the path and the yaw reference."""

    model_config = STRICT
    position: PositionSpec
    psi: ReferenceSpec


class PositionScenarioSpec(ScenarioSpec):
    """A scenario that flies a position path (docs/scenarios.md#position)."""

    references: PositionReferences  # type: ignore[assignment]
    position_controller: PositionControllerSpec = Field(default_factory=PositionControllerSpec)
    """the position loop around the inner controller"""


def flies_a_path(data: object) -> bool:
    """Whether the parsed file asks for a position path (and is validated by
    PositionScenarioSpec)."""
    if not isinstance(data, dict):
        return False
    refs = data.get("references")
    return "position_controller" in data or (isinstance(refs, dict) and "position" in refs)
