"""Per-channel tracking metrics, accumulated as the run goes (no per-step lists).

Every metric is a running sum or extreme over the control samples, from values the MCAP log also
holds (t, the outputs, the references, the commanded u and the saturation flag), so `btsmc
report` replays a log through this same accumulator and gets the same numbers as the run.

  rmse              sqrt(mean(e^2)) over every sample of the run, e = x - x_d (Eq. 17;
                    docs/btsmc.md#paper-tables)
  max_abs_error     max |e| over the run
  final_abs_error   |e| at the last sample
  overshoot         step channels only: the largest excursion past the final value, in % of the
                    step size (0 when the response never passes it)
  settling_time     step channels only: time after the step [s] until |e| stays within 2 % of
                    the step size for the rest of the run; None if the last sample is outside
  control_effort    integral of u^2 dt of the channel's own input (phi u2 [N^2 s], theta u3,
                    psi u4, z u1 [N^2 s]; the commanded u, held over each sample)
  chattering        total variation of that input per second, sum |u_k - u_(k-1)| / duration
  saturation_share  {'any_rotor': share of samples in which at least one rotor saturated}

A channel is a "step channel" when its scenario reference is a step
(docs/scenarios.md#references); the overshoot and settling dicts hold only those channels (empty
for a run with no step).
"""

from __future__ import annotations

import math
from collections.abc import MutableSequence, Sequence
from typing import Any

from btsmc import CHANNELS
from btsmc.state import Vec4

METRIC_NAMES = (
    "rmse",
    "max_abs_error",
    "final_abs_error",
    "overshoot",
    "settling_time",
    "control_effort",
    "chattering",
    "saturation_share",
)
SETTLING_BAND = 0.02
"""the settling band, a fraction of the step size (2 %)"""

INPUT_OF_CHANNEL = (1, 2, 3, 0)
"""index in (u1, u2, u3, u4) of each channel's own input: phi u2, theta u3, psi u4, z u1"""


def step_references(scenario: Any) -> dict[int, tuple[float, float, float]]:
    """{channel index: (initial, final, start [s])} for the scenario's step references."""
    if scenario is None:
        return {}
    refs = scenario.spec.references
    out = {}
    for i, c in enumerate(CHANNELS):
        spec = getattr(refs, c, None)  # None: set by the position loop
        if getattr(spec, "type", None) == "step":
            out[i] = (float(spec.from_), float(spec.value), float(spec.start))
    return out


# the accumulator as one flat row (`accumulate`): per channel the sum of e^2, max |e|, the last
# |e|, the effort and the total variation of its input, then the previous (u1..u4), whether there
# is one (1.0), the first and the previous sample's t [s], the saturated samples, the samples,
# and per step channel the largest excess past the final value, the last t outside the band
# (NaN: never) and whether the last sample was outside (1.0)
M_SUM_SQ, M_MAX, M_LAST, M_EFFORT, M_VAR, M_U_PREV = 0, 4, 8, 12, 16, 20
M_HAS_PREV, M_T_FIRST, M_T_PREV, M_SATURATED, M_COUNT = 24, 25, 26, 27, 28
M_EXCESS, M_LAST_OUT, M_OUT_NOW = 29, 33, 37
METRIC_COLS = 41

# a step channel's row of the step plan (`step_plan`): channel index (an int; -1: none), final
# value, direction (+-1), settling band, start [s]
STEP_COLS = 5

StepRow = tuple[int, float, float, float, float]


def new_accumulator() -> list[float]:
    """An empty accumulator row: zeros, the never-outside times NaN."""
    acc = [0.0] * METRIC_COLS
    acc[M_LAST_OUT : M_LAST_OUT + 4] = [math.nan] * 4
    return acc


def step_plan(scenario: Any) -> tuple[StepRow, ...]:
    """One STEP_COLS row per step reference of `scenario`, in CHANNELS order."""
    rows = []
    for i, (initial, final, start) in sorted(step_references(scenario).items()):
        size = abs(final - initial)
        direction = 1.0 if final >= initial else -1.0
        rows.append((i, final, direction, SETTLING_BAND * size, start))
    return tuple(rows)


def accumulate(
    acc: MutableSequence[float],
    plan: Sequence[StepRow],
    t: float,
    x: Vec4,
    r: Vec4,
    u_cmd: Vec4,
    saturated: bool,
) -> None:
    """Add one control sample to the accumulator row `acc` (METRIC_COLS floats, in place).

    plan: the step plan (`step_plan`; a row with channel -1 is padding); t [s]; x = (phi, theta,
    psi [rad], z [m]); r = the references, same order; u_cmd = the controller's (u1..u4);
    saturated = whether any rotor saturated at this sample. Unrolled over the four channels
    (it runs every control step); the offsets are the M_* layout's."""
    e0, e1, e2, e3 = abs(x[0] - r[0]), abs(x[1] - r[1]), abs(x[2] - r[2]), abs(x[3] - r[3])
    acc[0] += e0 * e0  # M_SUM_SQ
    acc[1] += e1 * e1
    acc[2] += e2 * e2
    acc[3] += e3 * e3
    if e0 > acc[4]:  # M_MAX
        acc[4] = e0
    if e1 > acc[5]:
        acc[5] = e1
    if e2 > acc[6]:
        acc[6] = e2
    if e3 > acc[7]:
        acc[7] = e3
    acc[8], acc[9], acc[10], acc[11] = e0, e1, e2, e3  # M_LAST
    if acc[24] == 0.0:  # M_HAS_PREV
        acc[25] = t  # M_T_FIRST
    else:
        h = t - acc[26]  # M_T_PREV
        p1, p2, p3, p4 = acc[20], acc[21], acc[22], acc[23]  # M_U_PREV
        c1, c2, c3, c4 = u_cmd
        # INPUT_OF_CHANNEL: phi u2, theta u3, psi u4, z u1
        acc[12] += p2 * p2 * h  # M_EFFORT
        acc[13] += p3 * p3 * h
        acc[14] += p4 * p4 * h
        acc[15] += p1 * p1 * h
        acc[16] += abs(c2 - p2)  # M_VAR
        acc[17] += abs(c3 - p3)
        acc[18] += abs(c4 - p4)
        acc[19] += abs(c1 - p1)
    for row in plan:
        i, final, direction, band, start = row  # `step_plan`
        if i < 0 or t < start:
            continue
        xi = x[i]
        excess = (xi - final) * direction
        if excess > acc[29 + i]:  # M_EXCESS
            acc[29 + i] = excess
        outside = abs(xi - final) > band
        if outside:
            acc[33 + i] = t  # M_LAST_OUT
        acc[37 + i] = 1.0 if outside else 0.0  # M_OUT_NOW
    if saturated:
        acc[27] += 1.0  # M_SATURATED
    acc[20], acc[21], acc[22], acc[23] = u_cmd
    acc[24] = 1.0
    acc[26] = t
    acc[28] += 1.0  # M_COUNT


class RunMetrics:
    """Accumulates the run's metrics at each control sample, from values a log also holds.

    `add` takes only what the MCAP log records, so `btsmc report` can replay a log through the
    same accumulator and get the same numbers as the run.

    Args of `add`: t [s]; x = (phi, theta, psi [rad], z [m]); ref = the references, same order;
    u_cmd = the controller's (u1..u4); saturated = whether any rotor saturated at this sample.
    The scenario, when given, names the step references for overshoot and settling time.
    """

    def __init__(self, scenario: object | None = None) -> None:
        self._acc = new_accumulator()
        self._plan = step_plan(scenario)
        # per step channel: its size
        self._sizes = {
            i: abs(final - initial) for i, (initial, final, _) in step_references(scenario).items()
        }
        self._starts = {i: start for i, (_, _, start) in step_references(scenario).items()}

    @classmethod
    def from_accumulator(cls, scenario: object | None, acc: Sequence[float]) -> RunMetrics:
        """The metrics of a run whose samples were accumulated elsewhere (the batch engine's
        row of METRIC_COLS floats, by `accumulate` with this scenario's `step_plan`)."""
        m = cls(scenario)
        m._acc[:] = [float(v) for v in acc]
        return m

    @property
    def count(self) -> int:
        """the samples added so far"""
        return int(self._acc[M_COUNT])

    def add(self, t: float, x: Vec4, r: Vec4, u_cmd: Vec4, saturated: bool) -> None:
        """Add one control sample (`accumulate`)."""
        accumulate(self._acc, self._plan, t, x, r, u_cmd, saturated)

    def result(self) -> dict[str, dict[str, Any]]:
        """Every metric of METRIC_NAMES, per channel (see the module docstring)."""
        acc = self._acc
        count = self.count
        n = max(count, 1)
        t_first, t_prev = acc[M_T_FIRST], acc[M_T_PREV]
        # the last sample's input is held for one more sample period, as the plant holds it
        h_last = (t_prev - t_first) / (count - 1) if count > 1 else 0.0
        effort = list(acc[M_EFFORT : M_EFFORT + 4])
        if acc[M_HAS_PREV] != 0.0:
            for i in range(4):
                u = acc[M_U_PREV + INPUT_OF_CHANNEL[i]]
                effort[i] += u * u * h_last
        duration = (t_prev - t_first) + h_last
        out: dict[str, dict[str, Any]] = {
            "rmse": {c: math.sqrt(acc[M_SUM_SQ + i] / n) for i, c in enumerate(CHANNELS)},
            "max_abs_error": {c: acc[M_MAX + i] for i, c in enumerate(CHANNELS)},
            "final_abs_error": {c: acc[M_LAST + i] for i, c in enumerate(CHANNELS)},
            "overshoot": {},
            "settling_time": {},
            "control_effort": {c: effort[i] for i, c in enumerate(CHANNELS)},
            "chattering": {
                c: (acc[M_VAR + i] / duration if duration > 0.0 else 0.0)
                for i, c in enumerate(CHANNELS)
            },
            "saturation_share": {"any_rotor": int(acc[M_SATURATED]) / n},
        }
        for i in sorted(self._sizes):
            c = CHANNELS[i]
            size, start = self._sizes[i], self._starts[i]
            out["overshoot"][c] = 100.0 * acc[M_EXCESS + i] / size if size > 0.0 else 0.0
            if acc[M_OUT_NOW + i] != 0.0:
                out["settling_time"][c] = None
            else:
                last_out = acc[M_LAST_OUT + i]
                out["settling_time"][c] = 0.0 if math.isnan(last_out) else last_out + h_last - start
        return out
