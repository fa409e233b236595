"""The flight envelope: when a run's vehicle is lost, and why, checked once per control step.

A run whose vehicle leaves the envelope ends there with status `lost` and exit status 3; the one
line printed says when and why, e.g.

    t=2.410 s: z error 5.2 m exceeds limits.z_error (5 m)

and its log is closed up to that step, with the metrics up to then. The bounds are the scenario's
`limits:` block (docs/scenarios.md); each can be set, or switched off with `null`:

  tilt_deg        90     the body's z axis more than this from the vertical [deg]: flipped over
                         at 90 (cos(phi) cos(theta) < 0)
  attitude_error  2.0    |phi - phi_d|, |theta - theta_d| or |psi - psi_d| [rad]: twice the paper's
                         largest reference step (the 1 rad of cos(0.5 t) at t = 0)
  z_error         5.0    |z - z_d| [m]
  speed           10.0   |z'|, the vertical speed [m/s] (x and y are not controlled, so their
                         speed is not judged): fifty times the paper's 0.2 m/s climb
  rate            30.0   |p|, |q| or |r|, the body rates [rad/s]

The paper's experiments reach at most the 1 rad attitude error of their sine's start and a few
cm of height error; a lost vehicle crosses one of these bounds within a second or so of losing
control, long before the numeric runaway bounds of btsmc/health.py (docs/allocation.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated

from pydantic import BaseModel, Field

from btsmc.errors import STRICT
from btsmc.state import Reference, State

Positive = Annotated[float, Field(gt=0.0)]


class LimitsSpec(BaseModel):
    """The scenario's `limits:` block: the envelope's bounds; `null` switches one off."""

    model_config = STRICT

    tilt_deg: Annotated[float, Field(gt=0.0, le=180.0)] | None = 90.0
    """the largest angle between the body's z axis and the vertical [deg]"""
    attitude_error: Positive | None = 2.0
    """the largest |phi - phi_d|, |theta - theta_d|, |psi - psi_d| [rad]"""
    z_error: Positive | None = 5.0
    """the largest |z - z_d| [m]"""
    speed: Positive | None = 10.0
    """the largest vertical speed |z'| [m/s]"""
    rate: Positive | None = 30.0
    """the largest body rate |p|, |q|, |r| [rad/s]"""


def _past(value: float, limit: float) -> str:
    """`value` with the fewest significant digits (3 to 8) that tell it from `limit`."""
    for digits in range(3, 9):
        text = f"{value:.{digits}g}"
        if text != f"{limit:.{digits}g}":
            return text
    return text


EnvelopeConstants = tuple[float, float, float, float, float]
"""the envelope's bounds as one row (`Envelope.constants()`): cos(tilt) (-inf: off), attitude
error [rad], z error [m], vertical speed [m/s], body rate [rad/s] (inf: off)"""
ENV_COLS = 5


def inside(
    k: EnvelopeConstants, s: Sequence[float], body_rates: Sequence[float], xd: Sequence[float]
) -> bool:
    """True when the state `s` (State's field order: t, phi, theta, psi, their rates, z,
    z_rate), with its body rates (p, q, r) [rad/s], is inside the envelope `k` around the
    references xd (phi, theta, psi [rad], z [m]). Cheap: two cosines and a few comparisons."""
    cos_tilt, att, z_err, speed, rate = k
    p, q, r = body_rates[0], body_rates[1], body_rates[2]
    return (
        math.cos(s[1]) * math.cos(s[2]) >= cos_tilt
        and abs(s[1] - xd[0]) <= att
        and abs(s[2] - xd[1]) <= att
        and abs(s[3] - xd[2]) <= att
        and abs(s[7] - xd[3]) <= z_err
        and abs(s[8]) <= speed
        and abs(p) <= rate
        and abs(q) <= rate
        and abs(r) <= rate
    )


class Envelope:
    """`check(t, state, ref)` is None inside the envelope, else the one line that says why."""

    def __init__(self, limits: LimitsSpec | None = None) -> None:
        self.limits = limits = limits if limits is not None else LimitsSpec()
        inf = math.inf
        self._k: EnvelopeConstants = (
            math.cos(math.radians(limits.tilt_deg)) if limits.tilt_deg else -inf,
            limits.attitude_error if limits.attitude_error is not None else inf,
            limits.z_error if limits.z_error is not None else inf,
            limits.speed if limits.speed is not None else inf,
            limits.rate if limits.rate is not None else inf,
        )

    def constants(self) -> EnvelopeConstants:
        """The bounds as one ENV_COLS row, the first argument of `inside` (what the batch
        engine packs)."""
        return self._k

    def check(self, t: float, state: State, ref: Reference) -> str | None:
        """None when `state` is inside the envelope at time t [s], else the reason (one line)."""
        if inside(self._k, state, state.body_rates, ref.value):
            return None
        return f"t={t:.3f} s: {self._why(state, ref)}"

    def _why(self, state: State, ref: Reference) -> str:
        lim = self.limits
        tilt = math.degrees(
            math.acos(max(-1.0, min(1.0, math.cos(state.phi) * math.cos(state.theta))))
        )
        if lim.tilt_deg is not None and tilt > lim.tilt_deg:
            return (
                f"tilt {_past(tilt, lim.tilt_deg)} deg exceeds limits.tilt_deg "
                f"({lim.tilt_deg:g} deg)"
            )
        xd = ref.value
        x = (state.phi, state.theta, state.psi)
        for name, value, want in zip(("phi", "theta", "psi"), x, xd, strict=False):
            err = abs(value - want)
            if lim.attitude_error is not None and err > lim.attitude_error:
                return (
                    f"{name} error {_past(err, lim.attitude_error)} rad exceeds "
                    "limits.attitude_error "
                    f"({lim.attitude_error:g} rad)"
                )
        err = abs(state.z - xd[3])
        if lim.z_error is not None and err > lim.z_error:
            return f"z error {_past(err, lim.z_error)} m exceeds limits.z_error ({lim.z_error:g} m)"
        if lim.speed is not None and abs(state.z_rate) > lim.speed:
            speed = _past(abs(state.z_rate), lim.speed)
            return f"vertical speed {speed} m/s exceeds limits.speed ({lim.speed:g} m/s)"
        for name, value in zip(("p", "q", "r"), state.body_rates, strict=True):
            if lim.rate is not None and abs(value) > lim.rate:
                return (
                    f"body rate {name} {_past(abs(value), lim.rate)} rad/s exceeds limits.rate "
                    f"({lim.rate:g} rad/s)"
                )
        return "a value is not finite"  # NaN fails every comparison above
