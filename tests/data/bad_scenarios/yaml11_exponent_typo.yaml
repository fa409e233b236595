# case: a YAML 1.2 number (read as one) next to a typo in a unit
version: 1
name: bad-case
duration: 1.0
timestep: 1e-3 s
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
