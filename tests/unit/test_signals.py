"""Stop requests in process: `handled` sets the request and restores the handlers, a second SIGINT
does not wait, and the loop stops at the request and closes its recorders.
"""

from __future__ import annotations

import os
import signal
import time

import pytest

from btsmc.cli.signals import StopRequest, handled
from tests.helpers import PID_PHI_STEP


def test_handled_sets_the_request_and_restores_the_handlers() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with handled() as stop:
        assert not stop.requested() and stop.exit_code == 0
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.01)  # let the handler run
        assert stop() and stop.requested()
        assert (stop.exit_code, stop.signal_name, stop.reason) == (
            143,
            "SIGTERM",
            "stopped by SIGTERM",
        )
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_second_sigint_does_not_wait() -> None:
    with pytest.raises(KeyboardInterrupt), handled() as stop:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
        assert stop.exit_code == 130
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)


def test_the_loop_stops_at_the_request_and_closes_its_recorders() -> None:
    """simulate() checks should_stop every CHUNK_STEPS steps; the summary carries the code."""
    from btsmc.loop import CHUNK_STEPS
    from btsmc.recorders.memory import MemoryRecorder
    from btsmc.scenario import scenario_from_document
    from btsmc.simulation import simulate
    from btsmc.yaml_source import parse_yaml

    text = PID_PHI_STEP.format(name="stopped", duration=10.0).replace("mujoco", "analytic")
    scenario = scenario_from_document(parse_yaml(text), "<test>", None, text)
    stop = StopRequest()
    calls = []

    def progress(done: int) -> None:
        calls.append(done)
        if done >= 2 * CHUNK_STEPS:
            stop.signum = signal.SIGTERM

    memory = MemoryRecorder()
    result = simulate(scenario, recorders=[memory], progress=progress, should_stop=stop)
    assert (result.status, result.exit_code, result.steps) == ("interrupted", 143, 2 * CHUNK_STEPS)
    assert result.message == "stopped by SIGTERM"
    assert memory.summary is not None and memory.summary.exit_code == 143
    assert memory.n == 2 * CHUNK_STEPS
