# BTSMC on real rotors: the paper's step, on MuJoCo with 0 <= w_i <= 60 rad/s and the rotors'
# 10 ms lag, with BTSMC's `rotors` tuning named explicitly (it is also the default under
# `actuation: rotors`; docs/allocation.md). Section 4's values (`tuning: paper`) are realisable
# only with ideal actuation: k = 100 with an exact sign swings u1 by about +-140 N against the
# 0-43 N the rotors make. The rotors tuning keeps every part of the design (fast terminal
# surface, RBF network, barrier super-twisting law) and changes only gains and smoothing:
# switching tanh with boundary layer 1, k 10, beta 0.3, b 5, rho 0.2, kappa 0.2, mu 10,
# barrier_guard 0.01, gamma 0.2, and -g known to the nominal model (README, real rotors).
version: 1
name: btsmc-rotors-step
description: BTSMC's rotors tuning on the paper's step, on MuJoCo with real rotor limits
duration: 20.0
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
  params:
    tuning: rotors
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}   # m
