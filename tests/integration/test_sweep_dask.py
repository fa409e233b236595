"""The same sweep file on Dask distributed: a local cluster of two worker processes.

`btsmc sweep --cluster ADDRESS` connects to a scheduler that already runs (here, a LocalCluster
this test starts) and must give the very table the local process pool gives.
"""

from __future__ import annotations

import importlib.util
import json

import pytest

from btsmc.sweep import load_sweep, run_sweep, write_table
from tests.helpers import ROOT, run_cli

distributed = pytest.importorskip("dask.distributed")

SWEEP = f"""\
version: 1
name: d
base: {ROOT / "scenarios" / "pid_step.yaml"}
overrides:
  duration: 1.0
  timestep: 0.001
grid:
  plant: [mujoco, analytic]
random:
  vehicle.inertia_scale: {{distribution: uniform, low: 0.9, high: 1.1}}
  disturbance_scale: {{distribution: uniform, low: 0.5, high: 2.0}}
  seed: {{distribution: integers, low: 0, high: 100}}
samples: 2
seed: 3
"""


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
    ) as c:
        yield c


@pytest.mark.slow
def test_cluster_address_gives_the_pool_table(tmp_path, cluster):
    sweep = tmp_path / "d.yaml"
    sweep.write_text(
        SWEEP.replace(
            "overrides:\n", "overrides:\n  disturbances: [{channel: z, type: noise, std: 0.5}]\n"
        )
    )
    pool = run_cli("sweep", str(sweep), "--jobs", "2", "--out", str(tmp_path / "pool"))
    assert pool.returncode == 0, pool.stderr
    dask = run_cli(
        "sweep",
        str(sweep),
        "--engine",
        "dask",
        "--cluster",
        cluster.scheduler_address,
        "--out",
        str(tmp_path / "dask"),
    )
    assert dask.returncode == 0, dask.stderr
    assert "on dask" in dask.stdout
    table = (tmp_path / "pool" / "d.csv").read_text()
    assert table == (tmp_path / "dask" / "d.csv").read_text()
    assert len(table.splitlines()) == 1 + 4
    # the cluster had its two workers
    assert len(cluster.scheduler_info["workers"]) == 2


def test_cluster_without_engine_keeps_the_batch_engine(tmp_path, cluster):
    """`--cluster ADDRESS` alone moves the default batch engine onto the cluster (one task per
    batch), with the table of the batch engine on this machine."""
    sweep = tmp_path / "d.yaml"
    sweep.write_text(SWEEP)
    here = run_cli("sweep", str(sweep), "--no-plot", "--out", str(tmp_path / "here"))
    assert here.returncode == 0, here.stderr
    there = run_cli(
        "sweep",
        str(sweep),
        "--cluster",
        cluster.scheduler_address,
        "--json",
        "--no-plot",
        "--out",
        str(tmp_path / "there"),
    )
    assert there.returncode == 0, there.stderr
    summary = json.loads(there.stdout.splitlines()[-1])
    assert summary["engine"] == "batch" and summary["cases"] == 4
    assert (tmp_path / "here" / "d.csv").read_text() == (tmp_path / "there" / "d.csv").read_text()


def test_engine_dask_starts_its_own_local_cluster(tmp_path):
    sweep = tmp_path / "d.yaml"
    sweep.write_text(SWEEP)
    loaded = load_sweep(sweep)
    on_dask = run_sweep(loaded, jobs=2, engine="dask")
    in_process = run_sweep(loaded, jobs=1)
    assert on_dask.engine == "dask" and on_dask.workers == 2
    write_table(on_dask, tmp_path / "a.csv")
    write_table(in_process, tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    assert [r["status"] for r in on_dask.rows] == ["ok"] * 4


@pytest.mark.slow
def test_local_cluster_listens_on_loopback_and_survives_a_killed_worker(tmp_path):
    """Scheduler, nannies, workers and dashboard bind 127.0.0.1 only; a worker killed with
    SIGKILL mid-sweep costs no case, and the sweep says which cases ran again."""
    import json
    import os
    import signal
    import subprocess
    import sys

    import psutil

    cases = 40
    sweep = tmp_path / "d.yaml"
    sweep.write_text(
        SWEEP.replace("duration: 1.0", "duration: 0.2")
        .replace("samples: 2", f"samples: {cases // 2}")
        .replace("plant: [mujoco, analytic]", "plant: [analytic, mujoco]")
    )
    args = ["sweep", str(sweep), "--engine", "dask", "--jobs", "2", "--json", "--no-plot"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "btsmc", *args, "--out", str(tmp_path / "o")],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"},
    )
    first = json.loads(proc.stdout.readline())  # a case has finished: the cluster is up
    tree = [psutil.Process(proc.pid), *psutil.Process(proc.pid).children(recursive=True)]
    listening = [
        c.laddr
        for p in tree
        for c in p.net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN
    ]
    assert len(listening) >= 4  # scheduler, dashboard, two workers at least
    assert {a.ip for a in listening} == {"127.0.0.1"}, listening
    workers = [p for p in tree[1:] if any("spawn_main" in x for x in p.cmdline())]
    assert len(workers) == 2
    workers[0].send_signal(signal.SIGKILL)
    rest, err = proc.stdout.read(), proc.stderr.read()
    assert proc.wait(timeout=300) == 0, err
    summary = json.loads(rest.splitlines()[-1])
    assert summary["cases"] == cases and summary["failed"] == 0 and "case" in first
    assert summary["retried"], err
    assert "re-ran after their worker died" in err
    dashboard = [x for x in err.splitlines() if "dask dashboard: " in x]
    if importlib.util.find_spec("bokeh") is not None:
        assert len(dashboard) == 1 and "dask dashboard: http://127.0.0.1:" in dashboard[0]
        port = int(dashboard[0].rsplit(":", 1)[1].split("/")[0])
        assert port in {a.port for a in listening}
    assert "Traceback" not in err
    assert len((tmp_path / "o" / "d.csv").read_text().splitlines()) == 1 + cases
