"""A recorder that passes every k-th sample on to another (figures, thinned logs)."""

from __future__ import annotations

import dataclasses
import math

from btsmc.recorders.base import Recorder, RunInfo, RunSummary, Sample


class DecimatedRecorder:
    """Forwards every `every`-th sample to `inner`, and tells it so in the RunInfo (its sample
    period and sample count), e.g. so that a 20 s run at 1e-4 s keeps 20,000 samples in a
    MemoryRecorder rather than 200,000."""

    def __init__(self, inner: Recorder, every: int) -> None:
        self.inner = inner
        self.every = max(1, every)
        self._count = 0

    def start(self, info: RunInfo) -> None:
        self._count = 0
        self.inner.start(
            dataclasses.replace(
                info,
                n_samples=math.ceil(info.n_samples / self.every),
                sample_period_s=info.sample_period_s * self.every,
            )
        )

    def record(self, sample: Sample) -> None:
        if self._count % self.every == 0:
            self.inner.record(sample)
        self._count += 1

    def close(self, summary: RunSummary) -> None:
        self.inner.close(summary)
