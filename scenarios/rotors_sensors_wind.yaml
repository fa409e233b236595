# rotors_sensors.yaml in the wind: the moderate manoeuvre flown on a consumer MEMS IMU at 1 kHz,
# a barometer-grade altimeter and a heading sensor at 50 Hz, 2 ms from measurement to controller
# and the complementary estimator in the loop (docs/sensing.md), under a 3 m/s mean wind along x
# with moderate Dryden turbulence and a 4 m/s 1-cos gust at 5 s, acting through the drag on the
# airspeed (docs/wind.md). The metrics stay on the truth.
version: 1
name: rotors-sensors-wind
description: the rotors manoeuvre through a MEMS IMU, altimeter, heading, 2 ms latency and the complementary estimator, in a 3 m/s wind with moderate turbulence and a gust
duration: 10.0
timestep: 0.001
seed: 7
plant: mujoco
actuation: rotors
controller:
  type: btsmc
references:
  phi:   {type: sine, amplitude: 0.15, omega: 1.0}
  theta: {type: sine, amplitude: 0.15, omega: 1.0, phase: 1.5707963267948966}   # 0.15 cos(t)
  psi:   {type: step, value: 0.5, start: 2.0}
  z:     {type: ramp, slope: 0.1}   # m/s
sensors:
  imu:
    rate: 1000                      # Hz
    gyro_noise_density: 1.7e-4      # rad/s/sqrt(Hz)
    gyro_bias_random_walk: 2.0e-5   # rad/s^2/sqrt(Hz)
    accel_noise_density: 2.0e-3     # m/s^2/sqrt(Hz)
    accel_bias_random_walk: 3.0e-3  # m/s^3/sqrt(Hz)
  altimeter: {rate: 50, noise_std: 0.02}     # m
  heading: {rate: 50, noise_std: 0.01}       # rad
  latency: 0.002                             # s
estimator:
  type: complementary
wind:
  mean: [3.0, 0.0, 0.0]                                  # m/s, world frame
  turbulence: {model: dryden, intensity: moderate}
  gusts: [{start: 5.0, duration: 1.0, amplitude: [4.0, 0.0, 0.0]}]   # m/s
