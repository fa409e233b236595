# The paper's sinusoidal experiment with disturbances (Section 4;
# docs/btsmc.md#section-4-experiments): Figs 10-11.
# The same pushes as paper-step-disturbed: J * 5 rad/s^2 and m * 2 m/s^2 from 10, 12, 14, 10 s.
version: 1
name: paper-sine-disturbed
description: Paper sinusoidal test with step disturbances from 10, 12, 14, 10 s (Figs 10-11)
duration: 20.0
timestep: 0.0001
plant: analytic
actuation: ideal
controller:
  type: btsmc
references:
  phi:   {type: sine, amplitude: 1.0, omega: 0.5}
  theta: {type: sine, amplitude: 1.0, omega: 0.5, phase: 1.5707963267948966}   # cos(0.5 t)
  psi:   {type: sine, amplitude: 1.0, omega: 1.0}
  z:     {type: ramp, slope: 0.2}
disturbances:
  - {channel: phi,   type: step, start: 10.0, magnitude: 0.1055}  # N m = J_x * 5 rad/s^2
  - {channel: theta, type: step, start: 12.0, magnitude: 0.1095}  # N m = J_y * 5 rad/s^2
  - {channel: psi,   type: step, start: 14.0, magnitude: 0.183}   # N m = J_z * 5 rad/s^2
  - {channel: z,     type: step, start: 10.0, magnitude: 2.8}     # N   = m * 2 m/s^2
