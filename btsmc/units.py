"""The units of the channels, their inputs and the metrics, for the tables the commands print.

The metrics are defined in btsmc/metrics.py (and docs/metrics.md): the tracking errors (rmse,
max_abs_error, final_abs_error) are in the channel's unit, overshoot in % of the step, settling
time in s, control effort in (input unit)^2 s, chattering in (input unit)/s, the saturation share
a fraction of the samples. Each channel's own input is phi u2, theta u3, z u1 [N] and psi u4, a
torque [N m] under the default `yaw_convention: torque` or sum(+-w_i^2) [rad^2/s^2] under `paper`
(docs/model.md#yaw-conventions).
"""

from __future__ import annotations

CHANNEL_UNITS = {"phi": "rad", "theta": "rad", "psi": "rad", "z": "m"}
"""the unit of each channel's output, reference and error"""
OUTPUT_UNITS = {**CHANNEL_UNITS, "x": "m", "y": "m"}
"""the channels' units and those of the uncontrolled position x, y (btsmc compare's outputs)"""
INPUT_NAMES = {"phi": "u2", "theta": "u3", "psi": "u4", "z": "u1"}
"""each channel's own input"""
YAW_INPUT_UNITS = {"torque": "N m", "paper": "rad²/s²"}
"""u4's unit under each yaw convention (docs/model.md#yaw-conventions)"""
UNKNOWN_YAW = "N m or rad²/s²"
"""u4's unit when the yaw convention is not known"""

ERROR_METRICS = ("rmse", "max_abs_error", "final_abs_error")
"""metrics in the channel's unit"""
INPUT_METRIC_UNITS = {"control_effort": "input² s", "chattering": "input/s"}
"""metrics of the channel's input, their unit in terms of the input's"""
OTHER_METRIC_UNITS = {"overshoot": "%", "settling_time": "s", "saturation_share": "fraction"}


def input_unit(channel: str, yaw_convention: str | None = "torque") -> str:
    """The unit of `channel`'s own input; None as the convention: not known."""
    if channel != "psi":
        return "N"
    return YAW_INPUT_UNITS.get(str(yaw_convention), UNKNOWN_YAW)


def input_label(channel: str, yaw_convention: str | None = "torque") -> str:
    """'u2 [N]', 'u4 [N m]': the channel's input and its unit."""
    return f"{INPUT_NAMES[channel]} [{input_unit(channel, yaw_convention)}]"


def metric_header(name: str) -> str:
    """The column head of a metric: its name and unit ('rmse [unit]' when the unit is the row's
    channel unit, 'chattering [input/s]' when it is that of the row's input)."""
    if name in ERROR_METRICS:
        return f"{name} [unit]"
    if name in INPUT_METRIC_UNITS:
        return f"{name} [{INPUT_METRIC_UNITS[name]}]"
    if name in OTHER_METRIC_UNITS:
        return f"{name} [{OTHER_METRIC_UNITS[name]}]"
    return name
