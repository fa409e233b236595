"""`btsmc bench` (btsmc/fair/): its intervals recomputed from its own per-draw CSV with
scipy.stats.bootstrap, the Wilson interval against published values, the CVaR and the paired
test, the same file giving the same files bit for bit, the --json lines, and bad bench files
refused with one line and exit 2. Short runs on the analytic plant."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.stats

from btsmc.cli.main import main as btsmc_main
from btsmc.fair.stats import cvar, mean_interval, paired_difference, wilson_interval
from tests.helpers import SCENARIOS

BENCH = f"""\
version: 1
name: quick
controllers:
  pid: {{}}
  smc: {{params: smc.yaml}}
  btsmc-k: {{type: btsmc, params: {{k: 40.0}}}}
scenarios: [{SCENARIOS / "paper_step.yaml"}, {SCENARIOS / "paper_sine.yaml"}]
overrides: {{plant: analytic, actuation: ideal, duration: 0.4, timestep: 0.001}}
random:
  vehicle.mass_scale: {{distribution: uniform, low: 0.8, high: 1.2}}
  vehicle.inertia_scale: {{distribution: normal, mean: 1.0, std: 0.1}}
  seed: {{distribution: integers, low: 0, high: 1000}}
samples: 12
seed: 4
baseline: pid
confidence: 0.9
resamples: 2000
"""


def write_bench(tmp_path: Path, text: str = BENCH) -> Path:
    (tmp_path / "smc.yaml").write_text("# as btsmc tune writes it\nk: 80.0\n")
    path = tmp_path / "bench.yaml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def bench_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bench")
    path = write_bench(tmp)
    code = btsmc_main(["bench", str(path), "--out", str(tmp / "out"), "--no-plot"])
    return tmp, code


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def bca(values: np.ndarray) -> tuple[float, float]:
    """scipy's BCa interval as the bench file asks for it (confidence 0.9, 2000 resamples,
    the generator seeded with the bench's seed, 4)."""
    res = scipy.stats.bootstrap(
        (values,),
        np.mean,
        n_resamples=2000,
        confidence_level=0.9,
        method="BCa",
        rng=np.random.default_rng(4),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def test_the_summary_intervals_are_scipy_bootstrap_of_the_written_draws(bench_run):
    tmp, code = bench_run
    assert code == 0
    draws = read_csv(tmp / "out" / "quick_draws.csv")
    summary = read_csv(tmp / "out" / "quick_summary.csv")
    assert len(draws) == 2 * 3 * 12
    assert len(summary) == 2 * 3 * 4 * 4  # scenarios x entrants x metrics x channels
    checked = 0
    for row in summary:
        if row["channel"] not in ("phi", "z") or row["metric"] not in ("rmse", "chattering"):
            continue
        mine = [
            d for d in draws if d["scenario"] == row["scenario"] and d["entrant"] == row["entrant"]
        ]
        x = np.array([float(d[f"{row['metric']}.{row['channel']}"]) for d in mine])
        low, high = bca(x)
        assert float(row["mean"]) == float(np.mean(x))
        assert (float(row["mean_low"]), float(row["mean_high"])) == (low, high)
        assert float(row["mean_low"]) < float(row["mean"]) < float(row["mean_high"])
        if row["entrant"] != "pid":
            base = [
                float(d[f"{row['metric']}.{row['channel']}"])
                for d in draws
                if d["scenario"] == row["scenario"] and d["entrant"] == "pid"
            ]
            diff = x - np.array(base)
            assert (float(row["diff_low"]), float(row["diff_high"])) == bca(diff)
            assert float(row["wilcoxon_p"]) == float(scipy.stats.wilcoxon(diff).pvalue)
        checked += 1
    assert checked == 2 * 3 * 2 * 2


def test_the_tuned_parameter_file_and_inline_params_are_flown(bench_run):
    tmp, _ = bench_run
    draws = read_csv(tmp / "out" / "quick_draws.csv")
    assert {d["controller"] for d in draws if d["entrant"] == "btsmc-k"} == {"btsmc"}
    # CRN: draw i has the same vehicle and seed whoever flies it
    first = {(d["scenario"], d["draw"]): (d["seed"], d["vehicle.mass_scale"]) for d in draws}
    assert all(
        first[(d["scenario"], d["draw"])] == (d["seed"], d["vehicle.mass_scale"]) for d in draws
    )
    assert all(int(d["seed"]) % 2 == 1 for d in draws)  # the bench's seed stream


def test_the_same_file_gives_the_same_files_bit_for_bit(bench_run, tmp_path):
    tmp, _ = bench_run
    path = write_bench(tmp_path)
    assert (
        btsmc_main(
            [
                "bench",
                str(path),
                "--out",
                str(tmp_path / "out"),
                "--no-plot",
                "--engine",
                "pool",
                "--jobs",
                "1",
            ]
        )
        == 0
    )
    for name in ("quick_draws.csv", "quick_summary.csv", "quick.md"):
        assert (tmp_path / "out" / name).read_bytes() == (tmp / "out" / name).read_bytes()


def test_json_lines_are_the_summary_rows_then_a_closing_object(tmp_path, capsys):
    text = BENCH.replace("samples: 12", "samples: 3").replace("metrics", "m")
    text += "metrics: [rmse]\n"
    path = write_bench(tmp_path, text)
    assert btsmc_main(["bench", str(path), "--out", str(tmp_path / "o"), "--json"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert len(lines) == 2 * 3 * 4 + 1
    assert lines[0]["metric"] == "rmse" and lines[0]["diff_mean"] is None
    assert lines[4]["entrant"] == "smc" and isinstance(lines[4]["wilcoxon_p"], float)
    last = lines[-1]
    assert last["bench"] == "quick" and last["draws"] == 18 and last["finished"] == 18
    assert Path(last["markdown"]).is_file() and Path(last["plot.rmse"]).is_file()


def test_wilson_interval_against_published_values():
    # Newcombe (1998), Statistics in Medicine 17:857, Table I, method 3 (Wilson score)
    for k, n, low, high in (
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ):
        w = wilson_interval(k, n, 0.95)
        assert (round(w.low, 4), round(w.high, 4)) == (low, high)
        assert w.value == k / n
    assert all(math.isnan(v) for v in (wilson_interval(0, 0, 0.95).low,))


def test_cvar_is_the_mean_of_the_worst_tenth():
    values = list(range(1, 101))  # the worst 10: 91..100
    assert cvar(values) == 95.5
    assert cvar([3.0, 1.0, 2.0]) == 3.0  # ceil(0.3) = 1 value
    assert math.isnan(cvar([]))


def test_degenerate_samples_and_paired_zero_differences():
    same = mean_interval([2.0, 2.0, 2.0], 0.95, 0)
    assert (same.value, same.low, same.high) == (2.0, 2.0, 2.0)
    one = mean_interval([1.5], 0.95, 0)
    assert one.value == 1.5 and math.isnan(one.low)
    zero = paired_difference([1.0, 2.0], [1.0, 2.0], 0.95, 0)
    assert zero.p_value == 1.0 and zero.pairs == 2 and zero.mean.value == 0.0


def test_a_lost_draw_counts_in_the_lost_rate_and_not_in_the_means(tmp_path, capsys):
    # the z step starts 0.02 m off its reference: a z_error bound under that loses the vehicle
    text = BENCH.replace(
        "  seed: {distribution: integers",
        "  limits.z_error: {distribution: uniform, low: 0.015, high: 0.03}\n  seed: {distribution: integers",
    )
    text = text.replace(f", {SCENARIOS / 'paper_sine.yaml'}", "").replace(
        "samples: 12", "samples: 10"
    )
    path = write_bench(tmp_path, text)
    assert (
        btsmc_main(["bench", str(path), "--out", str(tmp_path / "o"), "--json", "--no-plot"]) == 3
    )
    captured = capsys.readouterr()
    draws = read_csv(tmp_path / "o" / "quick_draws.csv")
    # every draw with a bound under 0.02 m is lost, whoever flies it
    assert all(d["status"] == "lost" for d in draws if float(d["limits.z_error"]) < 0.02)
    rows = [json.loads(s) for s in captured.out.splitlines()[:-1]]
    counted = 0
    for row in rows:
        mine = [d for d in draws if d["entrant"] == row["entrant"]]
        lost = sum(d["status"] == "lost" for d in mine)
        assert lost > 0
        assert row["draws"] == 10 and row["lost"] == lost and row["finished"] == 10 - lost
        w = wilson_interval(lost, 10, 0.9)
        assert (row["lost_rate"], row["lost_rate_low"], row["lost_rate_high"]) == (
            w.value,
            w.low,
            w.high,
        )
        kept = [float(d[f"{row['metric']}.{row['channel']}"]) for d in mine if d["status"] == "ok"]
        if kept:
            assert row["mean"] == float(np.mean(kept))
        else:  # BTSMC's paper tuning dips first, past every bound: no mean, none claimed
            assert row["mean"] is None and row["mean_low"] is None and row["entrant"] == "btsmc-k"
        counted += lost
    total_lost = sum(d["status"] == "lost" for d in draws)
    assert counted == 16 * total_lost  # every row of an entrant counts its lost draws
    assert len(captured.err.strip().splitlines()) == total_lost


BAD = [
    ("samples: 12", "samples: 0", "bench.yaml:13: samples: must be >= 1"),
    ("baseline: pid", "baseline: lqr", "bench.yaml:15: baseline: "),
    ("  pid: {}", "  pid: {type: nosuch}", "controllers.pid: unknown controller type 'nosuch'"),
    ("k: 40.0", "kk: 40.0", "controllers.btsmc-k.params.kk: btsmc has no parameter 'kk'"),
    ("k: 40.0", "k: -1.0", "controllers.btsmc-k.params.k: must be"),
    ("params: smc.yaml", "params: missing.yaml", "parameter file 'missing.yaml' does not exist"),
    ("duration: 0.4", "durationn: 0.4", "overrides.durationn: "),
    (
        "low: 0.8",
        "low: 1.3",
        "random.vehicle.mass_scale.uniform: high (1.2) must be greater than low (1.3)",
    ),
    ("distribution: normal", "distribution: gauss", "unknown distribution 'gauss'"),
    ("confidence: 0.9", "confidence: 1.5", "confidence: "),
    ("version: 1", "version: 2", "version: "),
    (
        f"{SCENARIOS / 'paper_sine.yaml'}",
        "nope.yaml",
        "scenarios[1]: scenario file 'nope.yaml' does not exist",
    ),
]


@pytest.mark.parametrize(("old", "new", "expected"), BAD)
def test_bad_bench_files_get_one_line_and_exit_2(tmp_path, capsys, old, new, expected):
    assert old in BENCH
    path = write_bench(tmp_path, BENCH.replace(old, new))
    code = btsmc_main(["bench", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith(str(path)), err
    assert expected.replace("bench.yaml", str(path)) in err[0], err[0]
    assert not (tmp_path / "out").exists()


def test_the_bundled_pair_flies_the_same_experiments_on_held_out_draws(tmp_path):
    import yaml

    from btsmc.fair.bench_file import load_bench
    from tests.helpers import ROOT

    fair = ROOT / "benchmarks" / "fair"
    tune = yaml.safe_load((fair / "tune.yaml").read_text())
    bench = yaml.safe_load((fair / "bench.yaml").read_text())
    for key in ("scenarios", "overrides", "random"):
        assert tune[key] == bench[key], key
    names = [Path(s).stem for s in bench["scenarios"]]
    assert names == ["paper_step", "paper_sine", "paper_step_disturbed", "paper_sine_disturbed"]
    assert bench["overrides"]["plant"] == "mujoco" and bench["overrides"]["actuation"] == "rotors"
    assert bench["samples"] >= 200 and sorted(tune["controllers"]) == sorted(bench["controllers"])
    # the params come from the tune run's fragments; with hand tunings instead, every draw plans
    for c, entry in bench["controllers"].items():
        assert entry["params"] == f"tuned/{c}.yaml"
        (tmp_path / "tuned").mkdir(exist_ok=True)
        (tmp_path / "tuned" / f"{c}.yaml").write_text("{}\n")
    bench["scenarios"] = [str((fair / s).resolve()) for s in bench["scenarios"]]
    bench["samples"] = 2
    (tmp_path / "bench.yaml").write_text(yaml.safe_dump(bench))
    loaded = load_bench(tmp_path / "bench.yaml")
    assert loaded.planned.total == 4 * 3 * 2
    assert all(t.scenario_data["seed"] % 2 == 1 for t in loaded.planned.sweep.tasks)


def test_dry_run_counts_the_draws_and_flies_nothing(tmp_path, capsys):
    path = write_bench(tmp_path)
    assert btsmc_main(["bench", str(path), "--dry-run", "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().out.strip() == (
        "quick: 72 draws (2 scenarios x 3 controllers x 12 samples)"
    )
    assert btsmc_main(["bench", str(path), "--dry-run", "--json"]) == 0
    line = json.loads(capsys.readouterr().out)
    assert line == {"bench": "quick", "draws": 72, "entrants": ["pid", "smc", "btsmc-k"]}
    assert not (tmp_path / "o").exists()
