"""The controller's step in the kernels, chosen when they compile (docs/engines.md#start-up).

`controller_u` and `controller_unwind` route one case's ControlLaw rows to the flown
controller's law: BTSMC (btsmc/controllers/btsmc_law.py, Eq. 17-27 of docs/btsmc.md), SMC
(btsmc/controllers/smc.py) or PID (btsmc/controllers/pid.py), each the domain module's own
function. Called with a runtime controller code (the batch kernels: `law.ctype`), they branch on
it, and a kernel compiles all three laws in. Called with a compile-time constant code (a
`Literal[int]`: the single-run kernels of btsmc/single/kernels.py, one per law), the overloads
below pick that one law while numba types the kernel, so that the kernel compiles, caches and
loads the machine code of the flown law only. The arithmetic is the same either way: the numbers
are bit for bit the same.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import types
from numba.extending import overload, register_jitable

import btsmc.batch.laws  # noqa: F401  (registers input_gains, the PID and SMC laws with numba)
from btsmc.controllers.base import input_gains
from btsmc.controllers.btsmc_law import btsmc_law, btsmc_unwind
from btsmc.controllers.pid import pid_law, pid_unwind
from btsmc.controllers.smc import smc_law
from btsmc.mixer import channel_given_up
from btsmc.state import Vec4

CTRL_PID, CTRL_SMC, CTRL_BTSMC = 0, 1, 2
"""the controller codes of ControlLaw.ctype (btsmc/batch/pack.py CONTROLLER_CODES)"""

State9 = tuple[float, float, float, float, float, float, float, float, float]
"""the state in State's field order: t [s], phi, theta, psi [rad], their rates [rad/s],
z [m], z' [m/s]"""


@register_jitable
def btsmc_u(
    ctype: int, law: Any, c: int, t: float, s: State9, speeds: Vec4, xd: Vec4, dxd: Vec4, ddxd: Vec4
) -> Vec4:
    """BTSMC's u1..u4 for case c at t [s] (Eq. 17-27, docs/btsmc.md), g_i of Eq. 14 from the
    case's nominal model; xd, dxd, ddxd: the references and their two time derivatives."""
    g = input_gains(law.model[c], s[1], s[2])
    xs = (s[1], s[2], s[3], s[7])
    dxs = (s[4], s[5], s[6], s[8])
    return btsmc_law(t, xs, dxs, xd, dxd, ddxd, g, law.bt_params[c], law.bt_memory[c])


@register_jitable
def smc_u(
    ctype: int, law: Any, c: int, t: float, s: State9, speeds: Vec4, xd: Vec4, dxd: Vec4, ddxd: Vec4
) -> Vec4:
    """SMC's u1..u4 for case c (btsmc/controllers/smc.py `smc_law`); speeds: w_i [rad/s]."""
    return smc_law(law.gains[c], law.model[c], s, speeds, xd, dxd, ddxd, law.memory[c])


@register_jitable
def pid_u(
    ctype: int, law: Any, c: int, t: float, s: State9, speeds: Vec4, xd: Vec4, dxd: Vec4, ddxd: Vec4
) -> Vec4:
    """PID's u1..u4 for case c (btsmc/controllers/pid.py `pid_law`), over the control period."""
    return pid_law(law.gains[c], law.model[c], law.memory[c], law.control_dt, s, xd, dxd, ddxd)


@register_jitable
def btsmc_unwound(ctype: int, law: Any, c: int, t: float, s: State9, u: Vec4, got: Vec4) -> None:
    """BTSMC's anti-windup after a saturated step: u the commanded, got the realised u
    (btsmc/controllers/btsmc_law.py `btsmc_unwind`, docs/allocation.md)."""
    g = input_gains(law.model[c], s[1], s[2])
    btsmc_unwind(t, channel_given_up(u, got), g, law.bt_params[c], law.bt_memory[c])


@register_jitable
def smc_unwound(ctype: int, law: Any, c: int, t: float, s: State9, u: Vec4, got: Vec4) -> None:
    """SMC has no integrating state to unwind (Controller.realised)."""


@register_jitable
def pid_unwound(ctype: int, law: Any, c: int, t: float, s: State9, u: Vec4, got: Vec4) -> None:
    """PID's conditional integration after a saturated step (btsmc/controllers/pid.py)."""
    pid_unwind(law.gains[c], law.memory[c], u, got)


STEPS: dict[int, tuple[Callable[..., Vec4], Callable[..., None]]] = {
    CTRL_PID: (pid_u, pid_unwound),
    CTRL_SMC: (smc_u, smc_unwound),
    CTRL_BTSMC: (btsmc_u, btsmc_unwound),
}
"""each controller code's (u, unwind), with the arguments of `controller_u` and
`controller_unwind`"""


def controller_u(
    ctype: int, law: Any, c: int, t: float, s: State9, speeds: Vec4, xd: Vec4, dxd: Vec4, ddxd: Vec4
) -> Vec4:
    """The controller `ctype`'s u1..u4 for case c of the ControlLaw `law` at t [s] (the
    arguments as btsmc/batch/control.py `command` takes them)."""
    if ctype == CTRL_BTSMC:
        return btsmc_u(ctype, law, c, t, s, speeds, xd, dxd, ddxd)
    if ctype == CTRL_SMC:
        return smc_u(ctype, law, c, t, s, speeds, xd, dxd, ddxd)
    return pid_u(ctype, law, c, t, s, speeds, xd, dxd, ddxd)


def controller_unwind(
    ctype: int, law: Any, c: int, t: float, s: State9, u: Vec4, got: Vec4
) -> None:
    """The controller `ctype`'s anti-windup after a saturated step of case c: u the commanded,
    got the realised u1..u4 (btsmc/mixer.py `realised_u`, Eq. 10)."""
    if ctype == CTRL_BTSMC:
        btsmc_unwound(ctype, law, c, t, s, u, got)
    elif ctype == CTRL_PID:
        pid_unwound(ctype, law, c, t, s, u, got)


def _flown(ctype: types.Type, which: int, generic: Callable[..., Any]) -> Callable[..., Any]:
    """What numba compiles, inlined, for a call with the controller code type `ctype`: the one
    law's STEPS[code][which] for a constant code, else `generic` (all three)."""
    if isinstance(ctype, types.IntegerLiteral):
        return STEPS[ctype.literal_value][which]
    return generic


@overload(controller_u, prefer_literal=True, inline="always")
def _controller_u_compiled(
    ctype: int, law: Any, c: int, t: float, s: State9, speeds: Vec4, xd: Vec4, dxd: Vec4, ddxd: Vec4
) -> Callable[..., Any]:  # the parameters are the implementations' own (numba checks)
    return _flown(ctype, 0, controller_u)


@overload(controller_unwind, prefer_literal=True, inline="always")
def _controller_unwind_compiled(
    ctype: int, law: Any, c: int, t: float, s: State9, u: Vec4, got: Vec4
) -> Callable[..., Any]:  # the parameters are the implementations' own (numba checks)
    return _flown(ctype, 1, controller_unwind)


__all__ = ["CTRL_BTSMC", "CTRL_PID", "CTRL_SMC", "controller_u", "controller_unwind"]
