"""Batched runs: many cases of one plant, controller and timing stepped together (docs/batch.md).

The analytic plant's whole closed loop is compiled over a block of cases (btsmc/batch/
analytic.py); the MuJoCo plant runs on `mujoco.batch.Batch` with the compiled controllers
between its steps (btsmc/batch/mujoco_laws.py). The per-case numbers are those of
`btsmc.sim.simulate`.

numba caches each compiled function keyed by its own file only, but the batch's loop links in
the law of btsmc/controllers/btsmc_law.py (and a constant of btsmc/controllers/base.py) and
the pieces of btsmc/batch/laws.py and control.py: `_fresh_cache`
drops this package's cached machine code whenever any of those sources changed, so that the
loop can never run an old copy of a law.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_SOURCES = (
    _HERE / "laws.py",
    _HERE / "control.py",
    _HERE / "analytic.py",
    _HERE / "mujoco_laws.py",
    _HERE / "step.py",
    _HERE.parent / "plants" / "eq12.py",
    _HERE.parent / "plants" / "rotors.py",
    _HERE.parent / "plants" / "mujoco_io.py",
    _HERE.parent / "controllers" / "btsmc_law.py",
    _HERE.parent / "controllers" / "base.py",
    _HERE.parent / "rotations.py",
)
_COMPILED = ("laws", "control", "analytic", "mujoco_laws", "step")


def _cache_dirs() -> list[Path]:
    """Where numba keeps this package's cache: __pycache__ beside it, or NUMBA_CACHE_DIR."""
    dirs = [_HERE / "__pycache__"]
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        dirs.append(Path(user) / str(_HERE).lstrip(os.sep))
    return dirs


def _fresh_cache() -> None:
    digest = hashlib.sha256()
    for path in _SOURCES:
        digest.update(path.read_bytes())
    stamp = digest.hexdigest()
    for d in _cache_dirs():
        mark = d / "batch_sources.sha256"
        try:
            if mark.is_file() and mark.read_text() == stamp:
                continue
            if d.is_dir():
                for name in _COMPILED:
                    for f in d.glob(f"{name}.*.nb[ic]"):
                        f.unlink(missing_ok=True)
            d.mkdir(parents=True, exist_ok=True)
            mark.write_text(stamp)
        except OSError:  # a read-only install: numba then keeps no cache there either
            pass


_fresh_cache()

from btsmc.batch.api import BatchResult, run_batch, run_sweep_file  # noqa: E402
from btsmc.batch.engine import register  # noqa: E402

register()  # the sweep engine `batch`, where the sweep package has an engine registry

__all__ = ["BatchResult", "run_batch", "run_sweep_file"]
