# case: an optional key misspelt: unknown, with the key it most likely stands for
version: 1
name: bad-case
duration: 2.0
timestap: 0.001
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
