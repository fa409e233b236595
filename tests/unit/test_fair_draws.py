"""The shared draws evaluator (btsmc/fair/draws.py): common random numbers across entrants,
seed streams of tune and bench kept apart, the same plan giving the same rows bit for bit, and
bad entrants refused before anything flies. Short runs on the analytic plant."""

from __future__ import annotations

import pytest

from btsmc.errors import InputError
from btsmc.fair.draws import (
    DrawPlan,
    Entrant,
    evaluate,
    plan_draws,
    stream_seed,
)
from tests.helpers import SCENARIOS

QUICK = {
    "plant": "analytic",
    "actuation": "ideal",
    "duration": 0.3,
    "timestep": 0.001,
}
RANDOM = {
    "vehicle.mass_scale": {"distribution": "uniform", "low": 0.9, "high": 1.1},
    "seed": {"distribution": "integers", "low": 0, "high": 1000},
}
ENTRANTS = (
    Entrant("pid", "pid", {}),
    Entrant("smc", "smc", {}),
    Entrant("btsmc-k", "btsmc", {"k": 40.0}),
)


def plan(purpose: str = "bench", seed: int = 3, samples: int = 4, **changes) -> DrawPlan:
    fields = {
        "scenarios": (SCENARIOS / "paper_step.yaml", SCENARIOS / "paper_sine.yaml"),
        "overrides": QUICK,
        "random": RANDOM,
        "samples": samples,
        "seed": seed,
        "purpose": purpose,
        **changes,
    }
    return DrawPlan(**fields)


def test_draw_i_is_the_same_for_every_entrant():
    rows = evaluate(plan(), ENTRANTS, engine="pool", jobs=1)
    assert len(rows) == 2 * 3 * 4
    assert [(r.scenario, r.entrant, r.draw) for r in rows[:5]] == [
        ("paper_step", "pid", 0),
        ("paper_step", "pid", 1),
        ("paper_step", "pid", 2),
        ("paper_step", "pid", 3),
        ("paper_step", "smc", 0),
    ]
    by_draw: dict[tuple[str, int], list] = {}
    for r in rows:
        assert r.status == "ok", r.message
        by_draw.setdefault((r.scenario, r.draw), []).append(r)
    for same in by_draw.values():
        assert len(same) == 3
        assert all(r.values == same[0].values for r in same)
        assert all(r.seed == same[0].seed for r in same)
    # and the draws do differ from one another, and the entrants fly differently
    masses = {r.values["vehicle.mass_scale"] for r in rows}
    assert len(masses) == 4
    step0 = [r for r in rows if r.scenario == "paper_step" and r.draw == 0]
    assert len({r.metrics["rmse"]["phi"] for r in step0}) == 3


def test_tune_and_bench_seed_streams_never_meet():
    assert stream_seed(5, "tune") % 2 == 0 and stream_seed(5, "bench") % 2 == 1
    assert stream_seed(2**63 - 1, "bench") < 2**63
    for seed in (0, 7):
        tune = plan_draws(plan("tune", seed=seed, samples=10), ENTRANTS[:1])
        bench = plan_draws(plan("bench", seed=seed, samples=10), ENTRANTS[:1])
        tune_seeds = {t.scenario_data["seed"] for t in tune.sweep.tasks}
        bench_seeds = {t.scenario_data["seed"] for t in bench.sweep.tasks}
        assert tune_seeds and bench_seeds and not tune_seeds & bench_seeds
        tune_mass = [t.values["vehicle.mass_scale"] for t in tune.sweep.tasks]
        bench_mass = [t.values["vehicle.mass_scale"] for t in bench.sweep.tasks]
        assert tune_mass != bench_mass
    # a plan without a drawn seed flies the scenario's own seed, moved into its stream too
    fixed = {k: v for k, v in RANDOM.items() if k != "seed"}
    tune = plan_draws(plan("tune", random=fixed), ENTRANTS[:1])
    bench = plan_draws(plan("bench", random=fixed), ENTRANTS[:1])
    assert {t.scenario_data["seed"] for t in tune.sweep.tasks} == {0}
    assert {t.scenario_data["seed"] for t in bench.sweep.tasks} == {1}


def test_the_same_plan_gives_the_same_rows_bit_for_bit_on_the_batch_and_the_pool():
    small = plan(samples=3)
    first = evaluate(small, ENTRANTS, engine="batch", jobs=2)
    again = evaluate(small, ENTRANTS, engine="batch", jobs=1)
    pool = evaluate(small, ENTRANTS, engine="pool", jobs=1)
    assert first == again == pool
    assert all(r.status == "ok" for r in first)


def test_progress_counts_every_draw():
    seen: list[tuple[int, int]] = []
    evaluate(
        plan(samples=2),
        ENTRANTS[:2],
        engine="pool",
        jobs=1,
        progress=lambda d, t: seen.append((d, t)),
    )
    assert seen[-1] == (8, 8) and len(seen) == 8


@pytest.mark.parametrize(
    ("entrant", "expected"),
    [
        (Entrant("pid", "nosuch", {}), "controllers.pid: unknown controller type 'nosuch'"),
        (Entrant("pid", "pid", {"kq": 1.0}), "controllers.pid.params.kq: pid has no parameter"),
        (Entrant("smc", "smc", {"k": -5.0}), "controllers.smc.params.k: must be >= 0"),
    ],
)
def test_a_bad_entrant_is_one_line_naming_it(entrant, expected):
    with pytest.raises(InputError) as err:
        plan_draws(plan(source="bench.yaml"), [entrant])
    text = str(err.value)
    assert "\n" not in text and text.startswith("bench.yaml") and expected in text


def test_two_entrants_with_one_name_are_refused():
    with pytest.raises(InputError, match="used twice"):
        plan_draws(plan(), [ENTRANTS[0], ENTRANTS[0]])
