# case: explicit Euler on MuJoCo (its Euler is semi-implicit)
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: mujoco
integrator: euler
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
