"""`study`: the whole of `btsmc compare FILE`: the comparison with its MCAP log, the effects
when asked, and the figures.

It sits above btsmc/compare/effects.py and btsmc/compare/figures.py (which draws the effects), so
that each of those depends on the other one way only.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from btsmc.compare.core import DEFAULT_THRESHOLD, Comparison, compare
from btsmc.compare.effects import (
    EffectResult,
    measure_effects,
    rotor_limits,
    rotor_spin_closed_loop,
)
from btsmc.scenario import Scenario


def study(
    scenario: Scenario,
    *,
    log: bool = True,
    log_dir: Path | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    effects: bool = False,
    figures: Path | None = None,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    engine: str = "auto",
) -> Comparison:
    """`btsmc compare FILE`: compare `scenario` on both plants with both closed-loop runs in one
    MCAP log (btsmc/compare/log.py; under `log_dir`, default the scenario's; none if not `log`),
    then, if `effects`, measure each effect on MuJoCo's commands, the rotor limits and the
    spinning rotors (`extra['effects']`, `['rotor_limits']`, `['rotor_spin_closed_loop']`),
    then write the figures into `figures` if given (`extra['figures']`).

    `progress(n)`: as for `compare`. The study stops early, with what it has, when the comparison is interrupted or
    `should_stop()` holds after it (no effects then), or after the effects (no figures then).
    `engine`: what flies the two closed-loop runs (btsmc.simulate's `engine`).
    """
    from btsmc.compare.log import CompareLog

    compare_log = CompareLog(scenario, log_dir) if log else None
    try:
        comp = compare(
            scenario,
            log_recorders=compare_log.recorders if compare_log is not None else None,
            threshold=threshold,
            progress=progress,
            should_stop=should_stop,
            engine=engine,
        )
    finally:
        if compare_log is not None:
            compare_log.close()
    if compare_log is not None:
        comp.logs = compare_log.paths()
        comp.log = comp.logs[0] if comp.logs else None
    if comp.status == "interrupted" or (should_stop is not None and should_stop()):
        comp.stopped = "comparison"
        return comp
    results: list[EffectResult] = []
    if effects:
        omega_sq = comp.recordings["mujoco"].omega_sq
        results = measure_effects(scenario, omega_sq, threshold, should_stop=should_stop)
        comp.extra["effects"] = {r.effect.key: r.as_json() for r in results}
        comp.extra["rotor_limits"] = rotor_limits(comp, should_stop)
        comp.extra["rotor_spin_closed_loop"] = rotor_spin_closed_loop(comp, should_stop)
        if should_stop is not None and should_stop():
            comp.stopped = "effects"
            return comp
    if figures is not None:
        from btsmc.compare.figures import comparison_figures

        comp.extra["figures"] = [str(p) for p in comparison_figures(comp, results, figures)]
    return comp
