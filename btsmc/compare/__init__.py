"""The analytic model (Eq. 12-13) against MuJoCo rigid-body physics: `btsmc compare`.

- core: `compare` (both plants in closed loop, each run's commands replayed on the other),
  `Comparison`, `divergence`
- replay: the open-loop replay of a recorded command sequence
- effects: each modelling difference on its own; study: `study` (the whole command)
- amplitude: the attitude-amplitude sweep
- log, layout, figures, text: the MCAP log, its Foxglove layout, the PNGs, the readable report

`figures` is not imported here (it loads matplotlib); import `btsmc.compare.figures` for it.
"""

from __future__ import annotations

from btsmc.compare.amplitude import (
    DEFAULT_AMPLITUDES,
    DEFAULT_LIMIT,
    NoSineReference,
    Sweep,
    SweepRow,
    amplitude_sweep,
    parse_amplitudes,
    sine_channels,
    with_attitude_amplitude,
)
from btsmc.compare.core import (
    COMPARED_PLANTS,
    DEFAULT_THRESHOLD,
    DIVERGENCE_CHANNELS,
    Comparison,
    OpenLoop,
    compare,
    divergence,
    other_plant,
    rmse_relative_difference,
)
from btsmc.compare.effects import (
    EFFECTS,
    Effect,
    EffectResult,
    measure_effects,
    rotor_limits,
    rotor_spin_closed_loop,
)
from btsmc.compare.log import CompareLog, compare_log_name
from btsmc.compare.replay import Replay, ReplayRecorder, every_control_step, replay
from btsmc.compare.study import study

__all__ = [
    "COMPARED_PLANTS",
    "DEFAULT_AMPLITUDES",
    "DEFAULT_LIMIT",
    "DEFAULT_THRESHOLD",
    "DIVERGENCE_CHANNELS",
    "EFFECTS",
    "CompareLog",
    "Comparison",
    "Effect",
    "EffectResult",
    "NoSineReference",
    "OpenLoop",
    "Replay",
    "ReplayRecorder",
    "Sweep",
    "SweepRow",
    "amplitude_sweep",
    "compare",
    "compare_log_name",
    "divergence",
    "every_control_step",
    "measure_effects",
    "other_plant",
    "parse_amplitudes",
    "replay",
    "rmse_relative_difference",
    "rotor_limits",
    "rotor_spin_closed_loop",
    "sine_channels",
    "study",
    "with_attitude_amplitude",
]
