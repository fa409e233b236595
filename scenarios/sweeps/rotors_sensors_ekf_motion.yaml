# PID through the sensors of scenarios/rotors_sensors.yaml and the `ekf` estimator, on the
# analytic plant for the file's 10 s, at six values of the EKF's accel_motion_noise (the
# vehicle's own acceleration taken as accelerometer noise): the table of
# docs/sensing.md#the-ekf, its estimation_rmse columns.
version: 1
name: rotors-sensors-ekf-motion
description: the ekf's accelerometer trust against its estimation error
base: ../rotors_sensors.yaml
overrides:
  plant: analytic
  controller.type: pid
  estimator.type: ekf
grid:
  estimator.accel_motion_noise: [0.0, 1.0, 6.0, 15.0, 25.0, 50.0]
