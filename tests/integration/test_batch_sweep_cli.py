"""The batch engine as `btsmc sweep` runs it: on a Dask cluster (`--engine batch --cluster`),
with a worker killed mid-batch, and `--resume` after a `kill -9` of the sweep itself. Real
processes throughout (the CLI in a subprocess, a LocalCluster on 127.0.0.1, SIGKILL)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from btsmc.sweep import read_results
from btsmc.vehicle import PROJECT_ROOT
from tests.helpers import ROOT, run_cli


def _cli_sweep(tmp_path: Path, plant: str = "mujoco", duration: float = 0.15) -> Path:
    """A sweep of three blocks (one per controller), 8 cases each, on rotors with noise, a
    push, perturbed vehicles and motor time constants."""
    doc = {
        "version": 1,
        "name": f"batch-{plant}",
        "base": str(PROJECT_ROOT / "scenarios" / "paper_step.yaml"),
        "overrides": {
            "duration": duration,
            "plant": plant,
            "disturbances": [
                {"channel": "phi", "type": "noise", "std": 0.02},
                {"channel": "z", "type": "step", "start": 0.05, "magnitude": 2.8},
            ],
        },
        "grid": {"controller.type": ["pid", "smc", "btsmc"], "actuation": ["rotors"]},
        "random": {
            "vehicle.motor_time_constant_s": {"distribution": "uniform", "low": 0.0, "high": 0.03},
            "vehicle.mass_scale": {"distribution": "uniform", "low": 0.8, "high": 1.2},
        },
        "samples": 8,
        "seed": 11,
        "controller_model": "plant",
    }
    path = tmp_path / "cli.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.mark.slow
def test_batches_on_a_dask_cluster_give_the_pool_table(tmp_path: Path) -> None:
    """`--engine batch --cluster ADDRESS`: one Dask task per batch on a scheduler that runs
    already (a LocalCluster on 127.0.0.1), a worker killed mid-batch costs nothing."""

    distributed = pytest.importorskip("dask.distributed")

    sweep = _cli_sweep(tmp_path, duration=0.4)
    pool = run_cli(
        "sweep", str(sweep), "--engine", "pool", "--no-plot", "--out", str(tmp_path / "p")
    )
    assert pool.returncode == 0, pool.stderr
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        args = ["sweep", str(sweep), "--engine", "batch", "--cluster", cluster.scheduler_address]
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "btsmc",
                *args,
                "--json",
                "--no-plot",
                "--out",
                str(tmp_path / "d"),
            ],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"},
        )
        pids = client.run(os.getpid)
        busy: list[str] = []
        for _ in range(600):  # a batch is running on a worker: kill that worker
            busy = [w for w, keys in client.processing().items() if keys]
            if busy or proc.poll() is not None:
                break
            time.sleep(0.05)
        assert busy, "no batch ever ran"
        os.kill(pids[busy[0]], signal.SIGKILL)
        out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    summary = json.loads(out.splitlines()[-1])
    assert summary["engine"] == "batch" and summary["cases"] == 24 and summary["failed"] == 0
    assert summary["retried"] and "re-ran after their worker died" in err, err
    assert "Traceback" not in err
    table = (tmp_path / "p" / "batch-mujoco.csv").read_bytes()
    assert (tmp_path / "d" / "batch-mujoco.csv").read_bytes() == table


@pytest.mark.slow
def test_resume_after_a_killed_batch_sweep_writes_the_clean_table(tmp_path: Path) -> None:
    """Each batch's rows are in results.jsonl as the batch ends: a `kill -9` of the sweep loses
    only the batch under way, and `--resume` flies the missing cases only."""

    sweep = _cli_sweep(tmp_path, duration=1.0)
    clean = run_cli("sweep", str(sweep), "--no-plot", "--out", str(tmp_path / "c"))
    assert clean.returncode == 0, clean.stderr
    assert " on batch with " in clean.stdout  # the default engine
    out = ["--out", str(tmp_path / "k")]
    proc = subprocess.Popen(
        [sys.executable, "-m", "btsmc", "sweep", str(sweep), "--json", "--no-plot", *out],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert "case" in json.loads(proc.stdout.readline())  # the first batch has ended
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    finished = read_results(tmp_path / "k" / "results.jsonl")
    assert 1 <= len(finished) < 24
    resumed = run_cli(
        "sweep", str(sweep), "--resume", "--json", "--no-plot", "--out", str(tmp_path / "k")
    )
    assert resumed.returncode == 0, resumed.stderr
    ran = [json.loads(x)["case"] for x in resumed.stdout.splitlines()[:-1]]
    assert sorted(ran) == sorted(set(range(24)) - set(finished))
    assert (tmp_path / "k" / "batch-mujoco.csv").read_bytes() == (
        tmp_path / "c" / "batch-mujoco.csv"
    ).read_bytes()
