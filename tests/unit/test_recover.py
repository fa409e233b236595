"""The MCAP writer's flushes: a slow run's samples are in complete chunks on disk before the file
is closed, so that `btsmc recover` has something to rebuild.
"""

from __future__ import annotations

import time
from pathlib import Path

from tests.helpers import flushed_messages


def test_samples_reach_the_disk_within_a_second_of_wall_time(tmp_path: Path) -> None:
    """A slow run's samples are in complete chunks on disk before the file is closed."""
    from btsmc.mixer import MixerOutput
    from btsmc.recorders.base import RunInfo, RunSummary, Sample
    from btsmc.recorders.mcap import FLUSH_INTERVAL_S, McapRecorder, partial_path
    from btsmc.state import Disturbance, Reference, State

    info = RunInfo("slow", "mujoco", "rotors", "pid", 0, 1.0, 1e-3, 1e-3, 1e-3, 1000, ("phi.i",))
    recorder = McapRecorder(tmp_path / "slow.mcap")
    recorder.start(info)
    state = State(0.0, *(0.1,) * 8, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0),
                  (0.0, 0.0, 0.0), (34.0,) * 4)  # fmt: skip
    ref = Reference((0.1,) * 4, (0.0,) * 4, (0.0,) * 4)
    mix = MixerOutput((1.0,) * 4, (1.0,) * 4, (1.0,) * 4, (False,) * 4, (0.0,) * 4)
    for n in range(30):
        recorder.record(Sample(n * 1e-3, state, ref, (1.0,) * 4, mix, Disturbance((0.0,) * 3, 0.0), [0.5]))  # fmt: skip
        if n == 19:
            time.sleep(FLUSH_INTERVAL_S + 0.1)  # the next clock check (sample 20) flushes
    on_disk = flushed_messages(partial_path(recorder.path))
    recorder.close(RunSummary("ok", 30, 1.0, {}))
    assert on_disk >= 2 * 20  # tracking and diagnostics of the first 20 samples at least
