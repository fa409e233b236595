# case: an initial angle written in degrees: past limits.attitude_error, refused at validation
version: 1
name: bad-case
duration: 2.0
plant: analytic
controller:
  type: pid
initial_state: {theta: 30}
references:
  phi:   {type: constant, value: 0.0}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
