# The three controllers through sensors of three grades of gyro noise (the default MEMS IMU's
# density, x3 and x10) and two seeds, on the analytic plant for 2 s of
# scenarios/rotors_sensors.yaml: 3 x 3 x 2 = 18 cases. A grid over `sensors.*` keys like any
# other scenario field (docs/sensing.md).
version: 1
name: rotors-sensors-noise
description: PID, SMC and BTSMC through three grades of gyro noise
base: ../rotors_sensors.yaml
overrides:
  duration: 2.0
  plant: analytic
grid:
  controller.type: [pid, smc, btsmc]
  sensors.imu.gyro_noise_density: [1.7e-4, 5.1e-4, 1.7e-3]
  seed: [7, 8]
