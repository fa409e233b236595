"""The load-time checks of a scenario's `sensors:` and `estimator:` (docs/sensing.md#checks).

Each problem is (the field's path, what is wrong); btsmc/scenario/load.py turns the first into
the one-line bad-input error (exit 2). Negative noise is refused by the format itself
(btsmc/sensing/spec.py).
"""

from __future__ import annotations

from typing import Any

from btsmc.sensing.ekf_plan import ekf_noise_problem, foreign_key_problem
from btsmc.sensing.pipeline import period_steps

TIME_TOLERANCE = 1e-9

Problem = tuple[tuple[Any, ...], str]


def sensing_problem(spec: Any) -> Problem | None:
    """The first problem of `spec`'s sensing (a ScenarioSpec), or None."""
    sensors, estimator = spec.sensors, spec.estimator
    foreign = foreign_key_problem(estimator) if estimator is not None else None
    if foreign is not None:
        return foreign
    if sensors is None:
        if estimator is not None and estimator.type != "truth":
            return (
                ("estimator", "type"),
                f"{estimator.type!r} needs sensors, and the file has no `sensors:` block",
            )
        return None
    if getattr(spec.references, "position", None) is not None:
        return (
            ("sensors",),
            "not flown under a position path yet: the position loop reads the true position "
            "and velocity (docs/sensing.md#checks); give references.position or sensors, not both",
        )
    control_rate = 1.0 / (spec.control_period or spec.timestep)
    for name in ("imu", "altimeter", "heading", "position"):
        sensor = getattr(sensors, name)
        if sensor is not None and sensor.rate > control_rate * (1 + TIME_TOLERANCE):
            return (
                ("sensors", name, "rate"),
                f"{sensor.rate:g} Hz is faster than the control rate {control_rate:g} Hz",
            )
    if sensors.latency >= spec.duration:
        return (
            ("sensors", "latency"),
            f"{sensors.latency} s is not shorter than the run ({spec.duration} s)",
        )
    steps = sensors.latency / spec.timestep
    if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        return (
            ("sensors", "latency"),
            f"must be a whole multiple of the time step {spec.timestep} s, not "
            f"{sensors.latency} s ({steps:.6g} steps)",
        )
    kind = estimator.type if estimator is not None else "complementary"
    if kind in ("complementary", "ekf"):
        needs = (
            ("imu", sensors.imu is not None, "the gyro and accelerometer"),
            (
                "altimeter",
                sensors.altimeter is not None or sensors.position is not None,
                "z (an altimeter, or a position sensor)",
            ),
            ("heading", sensors.heading is not None, "yaw (a heading sensor)"),
        )
        for name, given, what in needs:
            if not given:
                return (
                    ("sensors", name),
                    f"the {kind} estimator needs {what}; add `sensors.{name}`",
                )
    if kind == "ekf":
        imu_period_s = period_steps(sensors.imu.rate, spec.timestep) * spec.timestep
        return ekf_noise_problem(sensors, estimator, imu_period_s)
    return None
