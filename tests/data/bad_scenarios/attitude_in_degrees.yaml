# case: an attitude step written in degrees: past limits.attitude_error, refused at validation
version: 1
name: bad-case
duration: 2.0
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 10}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
