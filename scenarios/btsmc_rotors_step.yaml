# BTSMC on real rotors: the paper's step, on MuJoCo with 0 <= w_i <= 60 rad/s.
#
# Not the paper's tuning. With Section 4's k = 100 and an exact sign (paper_step.yaml), u1 swings
# by about +-140 N against a 0-43 N rotor range and u2 by +-9.4 N, so the rotors clamp together
# and the vehicle cannot fly (erratum 27). This file keeps every part of the design (fast
# terminal surface, RBF network, super-twisting barrier gain) and only smooths it:
#   switching: tanh, boundary_layer 1.0  the switching term of u_eq smoothed (SPEC.md Part A.6)
#   k: 10                                 a reaching gain the rotors can deliver
#   beta: 0.3                             the fast-terminal surface with its linear core (B§2.3)
#   gravity_feedforward: true             -g known to the nominal model (SPEC.md B§4)
version: 1
name: btsmc-rotors-step
description: BTSMC smoothed to fly the paper's step on MuJoCo with real rotor limits
duration: 20.0
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
  params:
    switching: tanh
    boundary_layer: 1.0
    k: 10
    beta: 0.3
    gravity_feedforward: true
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}   # m
