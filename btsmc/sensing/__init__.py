"""Sensors and the estimator between them and the controller (docs/sensing.md).

spec.py: the `sensors:` and `estimator:` blocks; noise.py: the datasheet-to-discrete noise;
measure.py: the sensor models; filters.py: the complementary estimator; step.py: one physics
step of the sensing (the one source the loop and the batch share); pipeline.py: the per-case
driver; checks.py: the load-time checks of a scenario's sensing.
"""
