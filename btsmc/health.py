"""Numeric health of the run, checked once per physics step (ARCHITECTURE.md, errors at the edge).

A state that is not finite, or that runs away past these bounds, ends the run with exit 3:

  |phi|, |theta| (any value is finite; angles are not bounded), |psi| <= 1e4 rad
  angular rates |phi'|, |theta'|, |psi'| <= 1e3 rad/s   (about 160 turns per second)
  |x|, |y|, |z| <= 1e4 m;  |x'|, |y'|, |z'| <= 1e3 m/s
"""

from __future__ import annotations

import math

from btsmc.state import State

MAX_RATE_RAD_S = 1e3
MAX_POSITION_M = 1e4
MAX_SPEED_M_S = 1e3
MAX_YAW_RAD = 1e4


class HealthError(RuntimeError):
    """The run cannot go on: the message names the time and the channel."""


def check_state(s: State) -> None:
    """Raise HealthError if `s` is non-finite or past the runaway bounds."""
    total = s.phi + s.theta + s.psi + s.phi_rate + s.theta_rate + s.psi_rate + s.z + s.z_rate
    if (
        math.isfinite(total)
        and -MAX_RATE_RAD_S < s.phi_rate < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < s.theta_rate < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < s.psi_rate < MAX_RATE_RAD_S
        and -MAX_POSITION_M < s.z < MAX_POSITION_M
        and -MAX_SPEED_M_S < s.z_rate < MAX_SPEED_M_S
        and -MAX_YAW_RAD < s.psi < MAX_YAW_RAD
    ):
        return
    _explain(s)


def _explain(s: State) -> None:
    checks = (
        ("phi", s.phi, math.inf, "rad"),
        ("theta", s.theta, math.inf, "rad"),
        ("psi", s.psi, MAX_YAW_RAD, "rad"),
        ("phi_rate", s.phi_rate, MAX_RATE_RAD_S, "rad/s"),
        ("theta_rate", s.theta_rate, MAX_RATE_RAD_S, "rad/s"),
        ("psi_rate", s.psi_rate, MAX_RATE_RAD_S, "rad/s"),
        ("z", s.z, MAX_POSITION_M, "m"),
        ("z_rate", s.z_rate, MAX_SPEED_M_S, "m/s"),
    )
    for name, value, bound, unit in checks:
        if not math.isfinite(value):
            raise HealthError(f"t={s.t:.6f} s: {name} is not finite ({value})")
        if abs(value) >= bound:
            raise HealthError(f"t={s.t:.6f} s: {name} ran away: |{value:.6g}| {unit} >= {bound:g}")
    raise HealthError(f"t={s.t:.6f} s: the state is not finite")
