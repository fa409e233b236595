# case: a disturbance whose end precedes its start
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
disturbances:
  - {channel: theta, type: pulse, start: 0.6, end: 0.4, magnitude: 0.1}
