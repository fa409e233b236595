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
        spec = getattr(refs, c)
        if getattr(spec, "type", None) == "step":
            out[i] = (float(spec.from_), float(spec.value), float(spec.start))
    return out


class RunMetrics:
    """Accumulates the run's metrics at each control sample, from values a log also holds.

    `add` takes only what the MCAP log records, so `btsmc report` can replay a log through the
    same accumulator and get the same numbers as the run.

    Args of `add`: t [s]; x = (phi, theta, psi [rad], z [m]); ref = the references, same order;
    u_cmd = the controller's (u1..u4); saturated = whether any rotor saturated at this sample.
    The scenario, when given, names the step references for overshoot and settling time.
    """

    def __init__(self, scenario: object | None = None) -> None:
        self.count = 0
        self._sum_sq = [0.0, 0.0, 0.0, 0.0]
        self._max = [0.0, 0.0, 0.0, 0.0]
        self._last = [0.0, 0.0, 0.0, 0.0]
        self._effort = [0.0, 0.0, 0.0, 0.0]
        self._variation = [0.0, 0.0, 0.0, 0.0]
        self._u_prev: Vec4 | None = None
        self._t_first = 0.0
        self._t_prev = 0.0
        self._saturated = 0
        steps = step_references(scenario)
        self._steps = tuple(sorted(steps.items()))
        # per step channel: direction of the step, its size, the band, the start
        self._step_geometry = {
            i: (
                1.0 if final >= initial else -1.0,
                abs(final - initial),
                SETTLING_BAND * abs(final - initial),
                start,
            )
            for i, (initial, final, start) in steps.items()
        }
        self._excess = dict.fromkeys(steps, 0.0)
        self._last_outside: dict[int, float | None] = dict.fromkeys(steps)
        self._outside_now = dict.fromkeys(steps, False)
        # (channel, final, direction, band, start) per step channel, for the per-sample loop
        plan = []
        for i, (_, final, _) in self._steps:
            direction, _, band, start = self._step_geometry[i]
            plan.append((i, final, direction, band, start))
        self._step_plan = tuple(plan)

    def add(self, t: float, x: Vec4, r: Vec4, u_cmd: Vec4, saturated: bool) -> None:
        # unrolled over the four channels: it runs every control step
        e0, e1, e2, e3 = abs(x[0] - r[0]), abs(x[1] - r[1]), abs(x[2] - r[2]), abs(x[3] - r[3])
        sum_sq, mx = self._sum_sq, self._max
        sum_sq[0] += e0 * e0
        sum_sq[1] += e1 * e1
        sum_sq[2] += e2 * e2
        sum_sq[3] += e3 * e3
        if e0 > mx[0]:
            mx[0] = e0
        if e1 > mx[1]:
            mx[1] = e1
        if e2 > mx[2]:
            mx[2] = e2
        if e3 > mx[3]:
            mx[3] = e3
        self._last[:] = (e0, e1, e2, e3)
        prev = self._u_prev
        if prev is None:
            self._t_first = t
        else:
            h = t - self._t_prev
            effort, variation = self._effort, self._variation
            p1, p2, p3, p4 = prev
            c1, c2, c3, c4 = u_cmd
            # INPUT_OF_CHANNEL: phi u2, theta u3, psi u4, z u1
            effort[0] += p2 * p2 * h
            effort[1] += p3 * p3 * h
            effort[2] += p4 * p4 * h
            effort[3] += p1 * p1 * h
            variation[0] += abs(c2 - p2)
            variation[1] += abs(c3 - p3)
            variation[2] += abs(c4 - p4)
            variation[3] += abs(c1 - p1)
        if self._step_plan:
            excess_of, last_outside, outside_now = (
                self._excess,
                self._last_outside,
                self._outside_now,
            )
            for i, final, direction, band, start in self._step_plan:  # as _add_step
                if t < start:
                    continue
                xi = x[i]
                excess = (xi - final) * direction
                if excess > excess_of[i]:
                    excess_of[i] = excess
                outside = abs(xi - final) > band
                if outside:
                    last_outside[i] = t
                outside_now[i] = outside
        if saturated:
            self._saturated += 1
        self._u_prev = u_cmd
        self._t_prev = t
        self.count += 1

    def _add_step(self, t: float, x: Vec4, r: Vec4) -> None:
        geometry = self._step_geometry
        for i, (_, final, _) in self._steps:
            direction, _, band, start = geometry[i]
            if t < start:
                continue
            excess = (x[i] - final) * direction
            if excess > self._excess[i]:
                self._excess[i] = excess
            outside = abs(x[i] - final) > band
            if outside:
                self._last_outside[i] = t
            self._outside_now[i] = outside

    def result(self) -> dict[str, dict[str, Any]]:
        """Every metric of METRIC_NAMES, per channel (see the module docstring)."""
        n = max(self.count, 1)
        # the last sample's input is held for one more sample period, as the plant holds it
        h_last = (self._t_prev - self._t_first) / (self.count - 1) if self.count > 1 else 0.0
        effort = list(self._effort)
        if self._u_prev is not None:
            for i in range(4):
                u = self._u_prev[INPUT_OF_CHANNEL[i]]
                effort[i] += u * u * h_last
        duration = (self._t_prev - self._t_first) + h_last
        out: dict[str, dict[str, Any]] = {
            "rmse": {c: math.sqrt(self._sum_sq[i] / n) for i, c in enumerate(CHANNELS)},
            "max_abs_error": {c: self._max[i] for i, c in enumerate(CHANNELS)},
            "final_abs_error": {c: self._last[i] for i, c in enumerate(CHANNELS)},
            "overshoot": {},
            "settling_time": {},
            "control_effort": {c: effort[i] for i, c in enumerate(CHANNELS)},
            "chattering": {
                c: (self._variation[i] / duration if duration > 0.0 else 0.0)
                for i, c in enumerate(CHANNELS)
            },
            "saturation_share": {"any_rotor": self._saturated / n},
        }
        for i, _ in self._steps:
            c = CHANNELS[i]
            _, size, _, start = self._step_geometry[i]
            out["overshoot"][c] = 100.0 * self._excess[i] / size if size > 0.0 else 0.0
            if self._outside_now[i]:
                out["settling_time"][c] = None
            else:
                last_out = self._last_outside[i]
                out["settling_time"][c] = 0.0 if last_out is None else last_out + h_last - start
        return out
