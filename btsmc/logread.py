"""Reading a run back from its MCAP log, as full numpy arrays (the Python API of the logs).

    from btsmc.logread import read_log
    run = read_log("logs/paper_step_btsmc_mujoco_20250101T120000.mcap")
    run.data.t, run.data.x, run.data.u_cmd, ...   # MemoryRecorder arrays, one row per sample
    run.topics["tracking"]["phi.error"]           # any logged field, by its plot path
    run.summary_metrics                           # the run's own metrics

This module re-exports btsmc/recorders/mcap/reader.py, where the reader lives beside the writer
it inverts. Every message is held in memory; for a long log, btsmc/recorders/mcap/stream.py reads
the run in one pass in bounded memory.
"""

from btsmc.recorders.mcap.reader import (
    LogError,
    LoggedRun,
    RunHeader,
    read_log,
    read_logs,
    run_prefixes,
    sample_times,
)

__all__ = [
    "LogError",
    "LoggedRun",
    "RunHeader",
    "read_log",
    "read_logs",
    "run_prefixes",
    "sample_times",
]
