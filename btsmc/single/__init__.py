"""A single run on the compiled engine (docs/engines.md): `run`, `paper` and `compare` fly a
built-in controller on btsmc/batch/single.py's kernels by default, bit for bit the per-case
loop's numbers and log, at about the speed of the physics alone.

`compiled_supports(scenario)` is the one test of whether the compiled engine flies a scenario;
`choose_engine` turns `--engine auto|loop|compiled` into the engine that flies it.
"""

from __future__ import annotations

from btsmc.single.support import ENGINES, choose_engine, compiled_supports

__all__ = ["ENGINES", "choose_engine", "compiled_supports"]
