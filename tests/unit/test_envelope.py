"""The flight envelope (btsmc/envelope.py): when a vehicle is lost, and why."""

from __future__ import annotations

from btsmc.envelope import Envelope, LimitsSpec
from btsmc.state import Reference, State

ZERO3 = (0.0, 0.0, 0.0)


def _state(phi=0.0, theta=0.0, z=0.0, z_rate=0.0, r=0.0) -> State:
    return State(
        0.0, phi, theta, 0.0, 0.0, 0.0, 0.0, z, z_rate, ZERO3, ZERO3, (0.0, 0.0, 0.0, 1.0),
        (0.0, 0.0, r), (0.0,) * 4,
    )  # fmt: skip


REF = Reference((0.0,) * 4, (0.0,) * 4, (0.0,) * 4)


def test_the_envelope_says_when_and_why():
    env = Envelope()
    assert env.check(1.0, _state(phi=0.5, z=1.0), REF) is None
    assert env.check(2.41, _state(z=-5.2), REF) == (
        "t=2.410 s: z error 5.2 m exceeds limits.z_error (5 m)"
    )
    assert "exceeds limits.tilt_deg (90 deg)" in env.check(0.1, _state(phi=3.0), REF)
    assert "limits.speed" in env.check(0.1, _state(z_rate=-11.0), REF)
    assert "body rate r" in env.check(0.1, _state(r=31.0), REF)
    off = Envelope(LimitsSpec(z_error=None))
    assert off.check(0.1, _state(z=-50.0), REF) is None
