"""The single-run kernels specialised on the flown controller (docs/engines.md#start-up).

btsmc/batch/single.py's `fly_mujoco` and `fly_analytic` take the controller code (law.ctype)
as their first argument. Called from Python with it, they would compile (and, on a warm start,
load from numba's cache) the machine code of all three laws. The kernels here are one numba
dispatcher per law and plant, each a closure over its constant code: numba types the code as a
`Literal[int]`, btsmc/batch/flown_law.py's overloads pick that one law, and a BTSMC run
compiles, caches and loads BTSMC's machine code alone. They pass every other argument on as
they get it, so `kernel_for(plant, ctype)(...)` takes the generic kernel's arguments less
ctype, and gives its numbers bit for bit.

numba keys a closure's cache entry by its constants (the code), so the three laws' kernels
share one cache index per plant and stay apart in it; btsmc/batch/cache.py lists this module
among the kernel modules, so an edit of any law drops these kernels' cached code too.
"""

from __future__ import annotations

from typing import Any

from numba import njit
from numba.core.dispatcher import Dispatcher

from btsmc.batch.flown_law import CTRL_BTSMC, CTRL_PID, CTRL_SMC
from btsmc.batch.single import fly_analytic, fly_mujoco


def _mujoco_for(ctype: int) -> Dispatcher:
    """`fly_mujoco` with the controller code `ctype` fixed when it compiles."""

    @njit(cache=True, nogil=True)
    def fly_mujoco_law(  # type: ignore[no-untyped-def]
        n0, n1, read_first, timing, mj, rotors, law, record, pushes, draws, diag, rows, last,
        wind, wind_draws, sensing, extra,
    ):  # fmt: skip
        return fly_mujoco(
            ctype, n0, n1, read_first, timing, mj, rotors, law, record, pushes, draws, diag,
            rows, last, wind, wind_draws, sensing, extra,
        )  # fmt: skip

    return fly_mujoco_law


def _analytic_for(ctype: int) -> Dispatcher:
    """`fly_analytic` with the controller code `ctype` fixed when it compiles."""

    @njit(cache=True, nogil=True)
    def fly_analytic_law(  # type: ignore[no-untyped-def]
        n0, n1, timing, plant, rotors, law, record, pushes, draws, diag, rows, last, wind,
        wind_draws, sensing, extra,
    ):  # fmt: skip
        return fly_analytic(
            ctype, n0, n1, timing, plant, rotors, law, record, pushes, draws, diag, rows, last,
            wind, wind_draws, sensing, extra,
        )  # fmt: skip

    return fly_analytic_law


MUJOCO_PID, MUJOCO_SMC, MUJOCO_BTSMC = (_mujoco_for(c) for c in (CTRL_PID, CTRL_SMC, CTRL_BTSMC))
ANALYTIC_PID, ANALYTIC_SMC, ANALYTIC_BTSMC = (
    _analytic_for(c) for c in (CTRL_PID, CTRL_SMC, CTRL_BTSMC)
)

_KERNELS: dict[tuple[str, int], Any] = {
    ("mujoco", CTRL_PID): MUJOCO_PID,
    ("mujoco", CTRL_SMC): MUJOCO_SMC,
    ("mujoco", CTRL_BTSMC): MUJOCO_BTSMC,
    ("analytic", CTRL_PID): ANALYTIC_PID,
    ("analytic", CTRL_SMC): ANALYTIC_SMC,
    ("analytic", CTRL_BTSMC): ANALYTIC_BTSMC,
}


def kernel_for(plant: str, ctype: int) -> Any:
    """The single-run kernel of `plant` (mujoco | analytic) for the controller code `ctype`
    (btsmc/batch/flown_law.py CTRL_*)."""
    return _KERNELS[(plant, ctype)]


__all__ = ["kernel_for"]
