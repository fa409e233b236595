# case: a control period that is not a whole multiple of the time step
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
control_period: 0.0015
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
