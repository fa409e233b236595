# The paper's sinusoidal experiment (Section 4; docs/btsmc.md#section-4-experiments): Table 3,
# Figs 7-9.
# phi_d = sin(0.5 t), theta_d = cos(0.5 t) (a 1 rad error at t = 0), psi_d = sin(t) [rad];
# z_d = 0.2 t [m], a ramp (docs/model.md#e22-z-step-unit). Zero initial state (Table 3 cannot be
# matched from it: docs/model.md#e28-table-3-initial-conditions).
version: 1
name: paper-sine
description: Paper sinusoidal test (Table 3, Figs 7-9)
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
