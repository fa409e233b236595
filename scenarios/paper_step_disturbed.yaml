# The paper's step experiment with disturbances (Section 4; docs/btsmc.md#section-4-experiments):
# Figs 5-6.
# Steps of 5, 5, 5 rad/s^2 and 2 m/s^2 in the paper's d(t), written as the physical pushes
# J * 5 (0.1055, 0.1095, 0.183 N m) and m * 2 (2.8 N), from 10, 12, 14 and 10 s
# (docs/model.md#e23-disturbance-times).
version: 1
name: paper-step-disturbed
description: Paper step test with step disturbances from 10, 12, 14, 10 s (Figs 5-6)
duration: 20.0
timestep: 0.0001
plant: analytic
actuation: ideal
controller:
  type: btsmc
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}   # m
disturbances:
  - {channel: phi,   type: step, start: 10.0, magnitude: 0.1055}  # N m = J_x * 5 rad/s^2
  - {channel: theta, type: step, start: 12.0, magnitude: 0.1095}  # N m = J_y * 5 rad/s^2
  - {channel: psi,   type: step, start: 14.0, magnitude: 0.183}   # N m = J_z * 5 rad/s^2
  - {channel: z,     type: step, start: 10.0, magnitude: 2.8}     # N   = m * 2 m/s^2
