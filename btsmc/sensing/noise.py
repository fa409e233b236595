"""Discrete noise from the continuous parameters of an IMU datasheet (docs/sensing.md#noise-model).

The conventions of Kalibr's IMU noise model and of PX4/Gazebo's IMU plugin: a white noise of
density N [unit/sqrt(Hz)] sampled every dt [s] has the standard deviation N / sqrt(dt); a bias
random walk of density K [unit/s/sqrt(Hz)] moves by K sqrt(dt) per sample.

Plain functions over floats, registered with numba (`register_jitable`) so that the batch
compiles this very source.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable


@register_jitable
def white_sigma(density: float, dt_s: float) -> float:
    """Standard deviation of one sample of white noise: density / sqrt(dt)."""
    return density / math.sqrt(dt_s)


@register_jitable
def walk_sigma(random_walk: float, dt_s: float) -> float:
    """Standard deviation of one sample's step of a bias random walk: rw * sqrt(dt)."""
    return random_walk * math.sqrt(dt_s)
