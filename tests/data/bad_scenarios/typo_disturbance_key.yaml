# case: a disturbance's required key misspelt: the typo named at its line, with the key it misses
version: 1
name: bad-case
duration: 2.0
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
disturbances:
  - {channel: phi, type: step, magnitud: 0.1}
