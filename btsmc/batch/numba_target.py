"""numba's CPU target made ready for a process's first kernel (docs/engines.md#start-up).

The first compile or cache load of any numba function in a process initialises numba's CPU
target: it imports and installs numba's typing and lowering registries, and among them
numba/np/arraymath.py probes for a BLAS by importing `scipy.linalg.cython_blas`, which imports
the whole of scipy.linalg (about a tenth of a warm `btsmc run` process's start-up). No kernel of
btsmc calls BLAS. `ready_target` initialises the target with that probe answered "no BLAS"
when scipy.linalg is not loaded yet, and leaves the import system as it found it: the probe's
answer only sends numba's compiled `np.convolve` and `np.correlate` to their plain loop in this
process; `np.dot`, `np.linalg` and the rest ask for BLAS again when they compile, and get it.
"""

from __future__ import annotations

import sys

BLAS_PROBE = "scipy.linalg.cython_blas"
"""the module numba's BLAS probe imports"""


def ready_target() -> None:
    """Initialise numba's CPU target now (once per process; later calls return at once)."""
    from numba.core.registry import cpu_target

    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        cpu_target.target_context.refresh()  # initialised already, or the probe costs nothing
        return
    sys.modules[BLAS_PROBE] = None  # type: ignore[assignment]  # the import fails at once
    try:
        cpu_target.target_context.refresh()
    finally:
        if sys.modules.get(BLAS_PROBE, 0) is None:
            del sys.modules[BLAS_PROBE]


__all__ = ["ready_target"]
