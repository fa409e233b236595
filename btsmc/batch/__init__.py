"""Batched runs: many cases of one plant, controller and timing stepped together (docs/batch.md).

The analytic plant's whole closed loop is compiled over a block of cases (btsmc/batch/
analytic.py); the MuJoCo plant runs on `mujoco.batch.Batch` with the compiled controllers
between its steps (btsmc/batch/mujoco_laws.py). The per-case numbers are those of
`btsmc.simulate`.

numba caches each compiled function keyed by its own file only, but the kernels compile in laws
from the domain modules (btsmc/batch/laws.py): btsmc/batch/cache.py derives the key from the
source files of every function they compile in, and drops the cached machine code whenever any
of those sources changed, so that the loop can never run an old copy of a law.
"""

from __future__ import annotations

from btsmc.batch.cache import fresh_cache

fresh_cache()

from btsmc.batch.api import BatchResult, run_batch  # noqa: E402

__all__ = ["BatchResult", "run_batch"]
