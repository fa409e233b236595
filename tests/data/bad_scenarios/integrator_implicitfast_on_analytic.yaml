# case: a MuJoCo-only integrator on the analytic plant
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
integrator: implicitfast
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
