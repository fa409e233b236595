# case: a position path of a kind that does not exist
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  position: {type: spiral, center: [0.0, 0.0, 1.0]}
  psi: {type: constant, value: 0.0}
