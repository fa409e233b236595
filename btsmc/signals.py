"""References and disturbances as functions of simulated time.

References (docs/scenarios.md#references) give a value with its first and second time
derivatives, which the controllers need (x_d, x_d', x_d'' of Eq. 17 and 22). Disturbances
(docs/scenarios.md#disturbances) give a physical push: a body-frame torque [N m] on an attitude
channel, a world z force [N] on z. Noise is drawn from the run's own seeded generator, never the
global one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from btsmc import CHANNELS
from btsmc.state import Disturbance, Reference


class Signal:
    """A scalar reference: value, rate and acceleration at time t [s]."""

    def at(self, t: float) -> tuple[float, float, float]:
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class Constant(Signal):
    value: float

    def at(self, t: float) -> tuple[float, float, float]:
        return (self.value, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Step(Signal):
    """`initial` before `start` [s], `value` from then on; the derivatives are zero (no impulse)."""

    value: float
    start: float = 0.0
    initial: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return (self.value if t >= self.start else self.initial, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Sine(Signal):
    """amplitude * sin(omega t + phase) + offset; omega [rad/s], phase [rad]."""

    amplitude: float
    omega: float
    phase: float = 0.0
    offset: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        arg = self.omega * t + self.phase
        s, c = math.sin(arg), math.cos(arg)
        a, w = self.amplitude, self.omega
        return (a * s + self.offset, a * w * c, -a * w * w * s)


@dataclass(frozen=True, slots=True)
class Ramp(Signal):
    """offset before `start`, offset + slope (t - start) after; slope in units per second."""

    slope: float
    start: float = 0.0
    offset: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        if t < self.start:
            return (self.offset, 0.0, 0.0)
        return (self.offset + self.slope * (t - self.start), self.slope, 0.0)


class ReferenceSet:
    """The four channel references together, evaluated into a `Reference` value."""

    def __init__(self, signals: dict[str, Signal]) -> None:
        self.signals = tuple(signals[c] for c in CHANNELS)
        self._at = tuple(s.at for s in self.signals)

    def __call__(self, t: float) -> Reference:
        at_phi, at_theta, at_psi, at_z = self._at
        a, b, c, d = at_phi(t), at_theta(t), at_psi(t), at_z(t)
        return Reference(
            (a[0], b[0], c[0], d[0]), (a[1], b[1], c[1], d[1]), (a[2], b[2], c[2], d[2])
        )


@dataclass(frozen=True, slots=True)
class Push:
    """One disturbance term on one channel, active for start <= t < end.

    kind: 'step' (magnitude), 'pulse' (magnitude, with an end), 'sine'
    (amplitude sin(omega (t - start) + phase)) or 'noise' (std times a standard normal draw per
    physics step). Units: N m on phi/theta/psi (body torque), N on z (world force).
    """

    channel: str
    kind: str
    start: float
    end: float
    magnitude: float = 0.0
    amplitude: float = 0.0
    omega: float = 0.0
    phase: float = 0.0
    std: float = 0.0


class DisturbanceSet:
    """All disturbances of a scenario, summed per channel, applied on top of each other
    (docs/scenarios.md#disturbances). Noise draws come from a generator seeded by the scenario's
    `seed`, in blocks."""

    _BLOCK = 4096

    def __init__(self, pushes: Sequence[Push], seed: int) -> None:
        self.pushes = tuple(pushes)
        self.seed = seed
        self._index = {c: i for i, c in enumerate(CHANNELS)}
        self._noisy = tuple(p for p in self.pushes if p.kind == "noise")
        # per push, once: (channel index, kind, start, end, the push)
        self._plan = tuple((self._index[p.channel], p.kind, p.start, p.end, p) for p in self.pushes)
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._draws = np.empty((0, len(self._noisy)))
        self._next = 0

    @property
    def empty(self) -> bool:
        return not self.pushes

    def _draw(self) -> np.ndarray:
        if self._next >= len(self._draws):
            self._draws = self._rng.standard_normal((self._BLOCK, len(self._noisy)))
            self._next = 0
        row = self._draws[self._next]
        self._next += 1
        return row

    def __call__(self, t: float) -> Disturbance:
        if not self.pushes:
            return _ZERO
        total = [0.0, 0.0, 0.0, 0.0]
        draws = self._draw().tolist() if self._noisy else None
        k = 0
        active = False
        for index, kind, start, end, p in self._plan:
            if kind == "noise":
                value = p.std * draws[k] if draws is not None else 0.0
                k += 1
                if not start <= t < end:
                    continue
            elif not start <= t < end:
                continue
            elif kind == "sine":
                value = p.amplitude * math.sin(p.omega * (t - start) + p.phase)
            else:
                value = p.magnitude
            total[index] += value
            active = True
        if not active:  # nothing acts yet: the same zeros, without a new value
            return _ZERO
        return Disturbance((total[0], total[1], total[2]), total[3])


_ZERO = Disturbance((0.0, 0.0, 0.0), 0.0)
