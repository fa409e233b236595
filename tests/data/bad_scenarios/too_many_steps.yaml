# case: a run of more steps than the limit
version: 1
name: bad-case
duration: 1.0e6
timestep: 1.0e-6
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
