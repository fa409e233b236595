"""The faster forms of the sensing and wind path give the floats and draws of the plain ones
(docs/sensing.md#the-batch-engine): wrap_angle without fmod within a turn, the x and y rows'
sines beside their cosines (one sincos call each, compiled), and the batch's draws of a block
the run's end cuts short (only the rows it reads, into its own arrays)."""

from __future__ import annotations

import math

import numba
import numpy as np

from btsmc.batch.sensing import BlockSensing
from btsmc.plants.eq12 import translational_rates
from btsmc.scenario import load_scenario
from btsmc.sensing.measure import SENSOR_DRAWS, wrap_angle
from btsmc.sensing.pipeline import BLOCK_ROWS, sensor_generator
from btsmc.wind.field import WIND_DRAWS
from tests.helpers import ROOT

BODY = (0.5, 0.004, 0.005, 0.008, 3e-5, 0.3, 0.35, 0.4, 0.01, 0.012, 0.015, 9.81)
"""body constants in btsmc/plants/eq12.py's order (any positive numbers do)"""


def _angles() -> np.ndarray:
    """Angles [rad] across and beyond one turn, the range's edges and the odd floats."""
    rng = np.random.default_rng(11)
    edges = [0.0, -0.0, math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 3 * math.pi, 1e-300]
    edges += [np.nextafter(math.pi, 0.0), np.nextafter(-math.pi, 0.0), -1e-300, 1e300]
    edges += [np.nextafter(-math.pi, -4.0), math.inf, -math.inf, math.nan]
    return np.concatenate([rng.standard_normal(3000) * s for s in (0.1, 4.0, 1e6)] + [edges])


@numba.njit(cache=False)
def _wrapped(angles: np.ndarray) -> np.ndarray:  # pragma: no cover (numba)
    out = np.empty_like(angles)
    for i in range(angles.size):
        out[i] = wrap_angle(angles[i])
    return out


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """The same floats, NaN for NaN and the sign of zero included."""
    return np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


def test_wrap_angle_is_pythons_remainder_plain_and_compiled() -> None:
    angles = _angles()
    with np.errstate(invalid="ignore"):
        remainder = np.array([(a + math.pi) % (2.0 * math.pi) - math.pi for a in angles])
    plain = np.array([wrap_angle(float(a)) for a in angles])
    assert _same(plain, remainder)
    assert _same(_wrapped(angles), remainder)
    assert plain[:3000].min() >= -math.pi and plain[:3000].max() < math.pi


@numba.njit(cache=False)
def _rates(rows: np.ndarray, body: tuple, horizontal: bool) -> np.ndarray:  # pragma: no cover
    out = np.empty((rows.shape[0], 3))
    for i in range(rows.shape[0]):
        r = rows[i]
        wind = (r[8], r[9], r[10])
        out[i] = translational_rates(
            r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], wind, body, horizontal
        )
    return out


def test_the_compiled_translational_rows_are_the_plain_ones() -> None:
    rng = np.random.default_rng(5)
    rows = rng.standard_normal((4000, 11)) * np.array([2, 2, 2, 1, 1, 4, 10, 0.1, 3, 3, 1.0])
    rows[:500, 3:6] *= 1e-7  # near level
    rows[500:1000, 3:6] *= 1e4  # many turns
    for horizontal in (True, False):
        plain = np.array(
            [
                translational_rates(*map(float, r[:8]), tuple(map(float, r[8:])), BODY, horizontal)
                for r in rows
            ]
        )
        assert np.array_equal(_rates(rows, BODY, horizontal), plain)
        assert (plain[:, :2] != 0.0).any() == horizontal


def test_a_short_blocks_draws_are_the_first_rows_of_the_loops_block() -> None:
    sc = load_scenario(ROOT / "scenarios" / "rotors_sensors_wind.yaml").derive(
        duration=0.5, seed=4, **{"wind.gusts": []}
    )
    rows = 123
    sensing = BlockSensing([sc, sc.derive(seed=5)], np.array([9.81, 9.81]))
    sensing.fill(1, rows)
    loop_block = sensor_generator(5).standard_normal((BLOCK_ROWS, SENSOR_DRAWS))
    assert np.array_equal(sensing.cases.draws[1, :rows], loop_block[:rows])
    assert not sensing.cases.draws[0].any() and not sensing.cases.draws[1, rows:].any()
    wind, same = sc.wind(), sc.wind()
    assert wind is not None and same is not None
    out = np.zeros((rows, WIND_DRAWS))
    wind.fill(out)
    assert np.array_equal(out, same.next_block()[:rows])
