# The paper's step experiment (Section 4, docs/btsmc.md#section-4-experiments) flown by the PID
# baseline (docs/btsmc.md#pid).
version: 1
name: pid-step
description: PID baseline on the paper's step references (0.18, 0.10, 0.15 rad; 0.02 m)
duration: 20.0
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: pid
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}
