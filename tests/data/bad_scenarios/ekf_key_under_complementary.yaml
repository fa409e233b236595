# case: an ekf key under the complementary estimator (it would change nothing)
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
sensors:
  imu: {}
  altimeter: {rate: 50, noise_std: 0.02}
  heading: {rate: 50, noise_std: 0.01}
estimator: {type: complementary, heading_noise: 0.02}
