"""References and disturbances as functions of simulated time.

References (docs/scenarios.md#references) give a value with its first and second time
derivatives, which the controllers need (x_d, x_d', x_d'' of Eq. 17 and 22). Disturbances
(docs/scenarios.md#disturbances) give a physical push: a body-frame torque [N m] on an attitude
channel, a world z force [N] on z. Noise is drawn from the run's own seeded generator, never the
global one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np

from btsmc import CHANNELS
from btsmc.state import Disturbance, Reference

_new = tuple.__new__

Triple = tuple[float, float, float]


def constant_at(value: float, t: float) -> Triple:
    """(value, rate, acceleration) of a constant reference at t [s]."""
    return (value, 0.0, 0.0)


def step_at(value: float, start: float, initial: float, t: float) -> Triple:
    """A step: `initial` before `start` [s], `value` from then on (no impulse)."""
    return (value if t >= start else initial, 0.0, 0.0)


def sine_at(amplitude: float, omega: float, phase: float, offset: float, t: float) -> Triple:
    """amplitude sin(omega t + phase) + offset with its two derivatives; omega [rad/s]."""
    arg = omega * t + phase
    s, c = math.sin(arg), math.cos(arg)
    a, w = amplitude, omega
    return (a * s + offset, a * w * c, -a * w * w * s)


def ramp_at(slope: float, start: float, offset: float, t: float) -> Triple:
    """offset before `start` [s], offset + slope (t - start) after."""
    if t < start:
        return (offset, 0.0, 0.0)
    return (offset + slope * (t - start), slope, 0.0)


# a reference as one row (`reference_row`): kind, then up to four parameters
REF_CONSTANT, REF_STEP, REF_SINE, REF_RAMP = 0, 1, 2, 3
REF_COLS = 5

# a disturbance push as one row (`push_row`): channel index, kind, start, end [s], magnitude,
# amplitude, omega, phase, std, the index of its noise draw (-1: none)
P_CHANNEL, P_KIND, P_START, P_END, P_MAG, P_AMP, P_OMEGA, P_PHASE, P_STD, P_NOISE = range(10)
PUSH_COLS = 10
PUSH_NONE, PUSH_STEP, PUSH_PULSE, PUSH_SINE, PUSH_NOISE = -1, 0, 1, 2, 3
PUSH_KINDS = {"step": PUSH_STEP, "pulse": PUSH_PULSE, "sine": PUSH_SINE, "noise": PUSH_NOISE}

NO_PUSH = (0.0, 0.0, 0.0, 0.0)
"""what `disturbance_sum` returns when no push acts"""


def disturbance_sum(
    pushes: Sequence[Sequence[float]], draws: Sequence[float], t: float
) -> tuple[float, float, float, float]:
    """(tau_x, tau_y, tau_z [N m], f_z [N]) at t [s], summed over the push rows in file order
    (a row of kind PUSH_NONE is padding); `draws` is this step's standard normal draws, one per
    noise push. NO_PUSH itself when none acts."""
    t0 = t1 = t2 = t3 = 0.0
    active = False
    for p in pushes:
        kind = p[P_KIND]
        if kind == PUSH_NONE or not p[P_START] <= t < p[P_END]:
            continue
        if kind == PUSH_NOISE:
            value = p[P_STD] * draws[int(p[P_NOISE])]
        elif kind == PUSH_SINE:
            value = p[P_AMP] * math.sin(p[P_OMEGA] * (t - p[P_START]) + p[P_PHASE])
        else:
            value = p[P_MAG]
        ch = int(p[P_CHANNEL])
        if ch == 0:
            t0 += value
        elif ch == 1:
            t1 += value
        elif ch == 2:
            t2 += value
        else:
            t3 += value
        active = True
    if not active:
        return NO_PUSH
    return (t0, t1, t2, t3)


class Signal:
    """A scalar reference: value, rate and acceleration at time t [s]."""

    def at(self, t: float) -> tuple[float, float, float]:
        raise NotImplementedError

    def law(self) -> Callable[[float], tuple[float, float, float]]:
        """`at` as a function of t alone, the cheapest call for the per-step loop."""
        return self.at

    def row(self) -> list[float] | None:
        """The reference as a REF_COLS row (the batch engine's layout), or None when it has
        none (a signal of another kind)."""
        return None


@dataclass(frozen=True, slots=True)
class Constant(Signal):
    value: float

    def at(self, t: float) -> tuple[float, float, float]:
        return constant_at(self.value, t)

    def law(self) -> Callable[[float], tuple[float, float, float]]:
        return partial(constant_at, self.value)

    def row(self) -> list[float]:
        return [REF_CONSTANT, self.value, 0.0, 0.0, 0.0]


@dataclass(frozen=True, slots=True)
class Step(Signal):
    """`initial` before `start` [s], `value` from then on; the derivatives are zero (no impulse)."""

    value: float
    start: float = 0.0
    initial: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return step_at(self.value, self.start, self.initial, t)

    def law(self) -> Callable[[float], tuple[float, float, float]]:
        return partial(step_at, self.value, self.start, self.initial)

    def row(self) -> list[float]:
        return [REF_STEP, self.value, self.start, self.initial, 0.0]


@dataclass(frozen=True, slots=True)
class Sine(Signal):
    """amplitude * sin(omega t + phase) + offset; omega [rad/s], phase [rad]."""

    amplitude: float
    omega: float
    phase: float = 0.0
    offset: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return sine_at(self.amplitude, self.omega, self.phase, self.offset, t)

    def law(self) -> Callable[[float], tuple[float, float, float]]:
        return partial(sine_at, self.amplitude, self.omega, self.phase, self.offset)

    def row(self) -> list[float]:
        return [REF_SINE, self.amplitude, self.omega, self.phase, self.offset]


@dataclass(frozen=True, slots=True)
class Ramp(Signal):
    """offset before `start`, offset + slope (t - start) after; slope in units per second."""

    slope: float
    start: float = 0.0
    offset: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return ramp_at(self.slope, self.start, self.offset, t)

    def law(self) -> Callable[[float], tuple[float, float, float]]:
        return partial(ramp_at, self.slope, self.start, self.offset)

    def row(self) -> list[float]:
        return [REF_RAMP, self.slope, self.start, self.offset, 0.0]


class ReferenceSet:
    """The four channel references together, evaluated into a `Reference` value."""

    def __init__(self, signals: dict[str, Signal]) -> None:
        self.signals = tuple(signals[c] for c in CHANNELS)
        self._at = tuple(s.law() for s in self.signals)

    def __call__(self, t: float) -> Reference:
        at_phi, at_theta, at_psi, at_z = self._at
        a, b, c, d = at_phi(t), at_theta(t), at_psi(t), at_z(t)
        # tuple.__new__ builds the NamedTuple without its Python-level __new__ (every step)
        return _new(
            Reference,
            ((a[0], b[0], c[0], d[0]), (a[1], b[1], c[1], d[1]), (a[2], b[2], c[2], d[2])),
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
        self._noisy = tuple(p for p in self.pushes if p.kind == "noise")
        noise = iter(range(len(self._noisy)))
        self.rows = tuple(
            tuple(push_row(p, next(noise) if p.kind == "noise" else -1)) for p in self.pushes
        )
        """the pushes as PUSH_COLS rows, in file order (`disturbance_sum`)"""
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
        draws = self._draw().tolist() if self._noisy else ()
        total = disturbance_sum(self.rows, draws, t)
        if total is NO_PUSH:  # nothing acts yet: the same zeros, without a new value
            return _ZERO
        return Disturbance((total[0], total[1], total[2]), total[3])


def push_row(p: Push, noise_index: int) -> list[float]:
    """`p` as a PUSH_COLS row; `noise_index`: its column in a step's draws (-1: not noise)."""
    return [
        float(CHANNELS.index(p.channel)),
        float(PUSH_KINDS[p.kind]),
        p.start,
        p.end,
        p.magnitude,
        p.amplitude,
        p.omega,
        p.phase,
        p.std,
        float(noise_index),
    ]


_ZERO = Disturbance((0.0, 0.0, 0.0), 0.0)
