"""Sinks for the run's samples: in memory (arrays for figures and comparisons) and MCAP."""

from btsmc.recorders.base import Recorder, RunInfo, RunSummary, Sample
from btsmc.recorders.memory import MemoryRecorder

__all__ = ["MemoryRecorder", "Recorder", "RunInfo", "RunSummary", "Sample"]
