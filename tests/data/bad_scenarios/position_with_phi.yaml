# case: a position path and a phi reference together (the position loop sets phi)
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  position: {type: hover, center: [0.0, 0.0, 1.0]}
  phi: {type: step, value: 0.1}
  psi: {type: constant, value: 0.0}
