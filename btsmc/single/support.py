"""Which engine flies a single run: the per-case loop (btsmc/loop.py) or the compiled one
(btsmc/single/fly.py), from `--engine auto|loop|compiled` and what the scenario uses."""

from __future__ import annotations

from typing import TYPE_CHECKING

from btsmc.errors import InputError

if TYPE_CHECKING:
    from btsmc.scenario import Scenario

ENGINES = ("auto", "loop", "compiled")
"""`--engine`: auto (compiled when `compiled_supports` says so, else the loop), loop, compiled"""

SCENARIO_FIELDS = frozenset(
    [
        "actuation",
        "control_period",
        "controller",
        "description",
        "disturbances",
        "duration",
        "estimator",
        "initial_state",
        "limits",
        "log",
        "mixer",
        "model",
        "name",
        "plant",
        "references",
        "seed",
        "sensors",
        "timestep",
        "version",
        "wind",
        "integrator",
    ]
)
"""the scenario fields btsmc/batch/single.py's kernels implement: a field added to the format
(and perhaps to the batch's kernels) flies on the loop until these kernels implement it too"""

ABSENT_ONLY: tuple[str, ...] = ()
"""scenario fields the single-run kernels fly only when the file leaves them out (the batch's
kernels fly them; these do not yet): a run that gives one flies on the loop. None today:
sensors, the estimator, wind and a position path are flown (docs/engines.md)"""


def compiled_supports(scenario: Scenario) -> str | None:
    """Why the compiled engine cannot fly `scenario`, or None when it can.

    The one test of the dispatch: a scenario feature the compiled kernels do not implement
    (a scenario field, controller parameter, vehicle parameter or controller hook the batch
    does not know: btsmc/batch/features.py), or a scenario field the single-run kernels do not
    (SCENARIO_FIELDS), sends the run to the loop."""
    import numba

    from btsmc.batch.api import unbatched_reason
    from btsmc.scenario import ScenarioSpec

    if numba.config.DISABLE_JIT:  # the kernels call MuJoCo's C step: compiled code only
        return "numba's JIT is off (NUMBA_DISABLE_JIT)"
    reason = unbatched_reason(scenario.plant, scenario.controller)
    if reason is not None:
        return reason.replace("the batch", "the compiled engine")
    extra = sorted(set(ScenarioSpec.model_fields) - SCENARIO_FIELDS - set(ABSENT_ONLY))
    if extra:
        return f"the compiled engine does not implement scenario field {', '.join(extra)} yet"
    given = [name for name in ABSENT_ONLY if getattr(scenario.spec, name, None) is not None]
    if given:
        return f"the compiled engine does not fly {', '.join(given)} yet (the loop does)"
    for signal in scenario.references().signals:
        if signal.row() is None:
            return f"the reference {type(signal).__name__} has no compiled form"
    if scenario.plant == "mujoco":
        from btsmc.single.mujoco_data import mujoco_reachable

        return mujoco_reachable()
    return None


def choose_engine(
    scenario: Scenario, engine: str = "auto", *, custom: bool = False, live: bool = False
) -> str:
    """`loop` or `compiled` for a run of `scenario` asked for with `engine`.

    custom: the caller hands over its own plant, controller or recorded command (the loop
    flies those); live: served to Foxglove as it flies (paced to real time: the loop).
    `compiled` for a scenario it cannot fly is bad input (InputError, exit 2)."""
    if engine not in ENGINES:
        raise InputError("--engine", f"expected one of {', '.join(ENGINES)}, not {engine!r}")
    if engine == "loop":
        return "loop"
    why = "a plant or controller object given" if custom else None
    if live:
        why = "--live runs on the loop"
    why = why or compiled_supports(scenario)
    if why is None:
        return "compiled"
    if engine == "compiled":
        raise InputError(str(scenario.path or scenario.name), why, field="--engine compiled")
    return "loop"
