"""The scenario's `integrator:` (docs/scenarios.md#integrator, docs/model.md#integrators): its
names and what each one means on each plant, so that one name means one scheme on both.

- `rk4`: classic fourth-order Runge-Kutta, four evaluations per step. The analytic plant's
  default (btsmc/plants/eq12.py `rk4`); on MuJoCo `mjINT_RK4` (models/quadrotor.xml's own).
- `euler`: explicit (forward) Euler of all 12 states, x + h f(x), one evaluation, first order:
  crazyflow's default `euler`. Analytic plant only: MuJoCo has no explicit Euler.
- `semi_implicit_euler`: the rates first, then the positions and angles with the new rates,
  one evaluation, first order: crazyflow's `symplectic_euler`, MuJoCo's `mjINT_EULER` (which
  also takes joint damping implicitly; the bundled model has none).
- `implicitfast`, `implicit`: MuJoCo's `mjINT_IMPLICITFAST` and `mjINT_IMPLICIT` (implicit in
  the velocity-dependent forces), MuJoCo only.

Left out of a scenario: the analytic plant steps with `rk4`, MuJoCo with the MJCF's own
`<option integrator>`, as before the field existed.
"""

from __future__ import annotations

from typing import Any, Literal

from btsmc.errors import InputError
from btsmc.plants.eq12 import INTEGRATOR_EULER, INTEGRATOR_RK4, INTEGRATOR_SEMI_IMPLICIT_EULER

IntegratorName = Literal["rk4", "euler", "semi_implicit_euler", "implicitfast", "implicit"]
INTEGRATORS: tuple[str, ...] = ("rk4", "euler", "semi_implicit_euler", "implicitfast", "implicit")
"""every value `integrator:` takes"""

ANALYTIC_CODES = {
    "rk4": INTEGRATOR_RK4,
    "euler": INTEGRATOR_EULER,
    "semi_implicit_euler": INTEGRATOR_SEMI_IMPLICIT_EULER,
}
"""the analytic plant's schemes: name -> btsmc/plants/eq12.py INTEGRATOR_*"""

MUJOCO_NAMES = {
    "rk4": "mjINT_RK4",
    "semi_implicit_euler": "mjINT_EULER",
    "implicitfast": "mjINT_IMPLICITFAST",
    "implicit": "mjINT_IMPLICIT",
}
"""MuJoCo's schemes: name -> mujoco.mjtIntegrator member"""

_OWN = {"analytic": ANALYTIC_CODES, "mujoco": MUJOCO_NAMES}


def integrator_problem(plant: str, name: str | None) -> str | None:
    """What is wrong with `integrator: name` on `plant`, or None (absent, or a plant this module
    does not know: its factory decides)."""
    known = _OWN.get(plant)
    if name is None or known is None or name in known:
        return None
    hint = " (MuJoCo's Euler is semi-implicit: semi_implicit_euler)" if name == "euler" else ""
    return f"{name!r} is not an integrator of the {plant} plant; it has {', '.join(known)}{hint}"


def checked(plant: str, name: str | None, where: str = "integrator") -> None:
    """Raise InputError (exit 2; `where`: the file or run it came from) when
    `integrator: name` does not exist on `plant`."""
    problem = integrator_problem(plant, name)
    if problem is not None:
        raise InputError(where, problem, field="integrator")


def analytic_code(name: str | None) -> int:
    """The analytic plant's scheme for `integrator: name` (None: rk4, the default)."""
    checked("analytic", name)
    return ANALYTIC_CODES[name or "rk4"]


def set_mujoco_integrator(model: Any, name: str | None) -> None:
    """Set the MjModel's opt.integrator for `integrator: name`; None leaves the MJCF's own."""
    if name is None:
        return
    checked("mujoco", name)
    import mujoco

    model.opt.integrator = getattr(mujoco.mjtIntegrator, MUJOCO_NAMES[name])
