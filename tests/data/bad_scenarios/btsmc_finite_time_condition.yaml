# case: BTSMC with 2*beta*a - lambda <= 0 (Eq. 19)
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: btsmc
  params: {a: 2.0, lambda: 4.0}
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
