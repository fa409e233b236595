# case: `duration` misspelt: the loader names the typo at its line and the key it misses
version: 1
name: bad-case
duraton: 20
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
