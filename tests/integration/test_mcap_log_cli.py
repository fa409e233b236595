"""The MCAP log of the real CLI in a subprocess: stopped by SIGTERM it is a valid, indexed file;
with --live it serves the run to a Foxglove WebSocket client while writing the same log.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

from mcap.reader import make_reader

from btsmc.logread import read_log
from tests.helpers import kill_if_running, popen_cli, start_long_run, topic_counts, write_scenario


def _partial_size(directory: Path) -> int:
    files = list(directory.glob("*.partial"))
    return files[0].stat().st_size if files else 0


def test_sigterm_mid_run_leaves_a_valid_indexed_file(tmp_path: Path) -> None:
    """The real CLI in a subprocess, stopped by SIGTERM while it runs: exit 143, a closed log."""
    proc, logs = start_long_run(
        tmp_path, "long", stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        deadline = time.monotonic() + 120
        while _partial_size(logs) < 50_000:  # running, and past its first flushes
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=120)
    finally:
        kill_if_running(proc)
    assert proc.returncode == 143
    assert not list(logs.glob("*.partial"))
    (path,) = logs.glob("*.mcap")
    assert json.loads(out.splitlines()[-1])["log"] == str(path)
    run = read_log(path)
    assert run.summary["status"] == "interrupted" and run.summary["exit_code"] == "143"
    steps = int(run.summary["steps"])
    assert 0 < steps < 600_000 and steps % 2000 == 0  # stopped at a stop-flag check
    assert run.counts["/quad/tracking"] == steps == run.data.n
    with open(path, "rb") as f:
        assert len(make_reader(f).get_summary().chunk_indexes) >= 1


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_live_serves_the_run_over_the_sdk_websocket(tmp_path: Path) -> None:
    """`btsmc run --live` advertises the log's topics to a Foxglove WebSocket client on
    loopback while it runs, and still writes the same log."""
    import asyncio

    from tornado.websocket import websocket_connect

    scenario = write_scenario(tmp_path, name="live", duration=1.0, timestep=0.001)
    port = _free_port()
    proc = popen_cli(
        ["run", str(scenario), "--live", "--live-port", str(port),
         "--log-dir", str(tmp_path / "logs"), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip

    async def advertised() -> set[str]:
        for _ in range(600):
            try:
                ws = await websocket_connect(
                    f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]
                )
                break
            except OSError:
                assert proc.poll() is None
                await asyncio.sleep(0.05)
        topics: set[str] = set()
        while len(topics) < 5:
            message = await asyncio.wait_for(ws.read_message(), 30)
            assert message is not None
            if isinstance(message, str) and json.loads(message)["op"] == "advertise":
                topics |= {c["topic"] for c in json.loads(message)["channels"]}
        ws.close()
        return topics

    try:
        topics = asyncio.run(advertised())
        out, _ = proc.communicate(timeout=120)
    finally:
        kill_if_running(proc)
    assert proc.returncode == 0
    assert topics == {"/tf", "/quad/scene", "/quad/body", "/quad/tracking",
                      "/quad/diagnostics"}  # fmt: skip
    result = json.loads(out.splitlines()[-1])
    assert result["wall_s"] >= 0.9  # paced to real time: 1 s of simulated time
    assert topic_counts(Path(result["log"]))["/quad/tracking"] == 1000
