"""An outside controller for btsmc, kept to the controller contract (docs/controllers.md)."""

from my_controller.pd import PDController, PDParams

__all__ = ["PDController", "PDParams"]
