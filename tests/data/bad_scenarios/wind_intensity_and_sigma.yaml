# case: turbulence given both an intensity and sigma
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
wind:
  turbulence: {intensity: light, sigma: [1.0, 1.0, 1.0]}
