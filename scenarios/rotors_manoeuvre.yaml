# A moderate manoeuvre on MuJoCo with real rotor limits: roll and pitch sines of 0.15 rad a
# quarter period apart, a 0.5 rad yaw step at 2 s and a slow climb of 0.1 m/s. Each controller
# flies it with its defaults (the `rotors` tuning under `actuation: rotors`, docs/allocation.md).
version: 1
name: rotors-manoeuvre
description: 0.15 rad roll and pitch sines, a 0.5 rad yaw step at 2 s and a 0.1 m/s climb
duration: 20.0
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
references:
  phi:   {type: sine, amplitude: 0.15, omega: 1.0}
  theta: {type: sine, amplitude: 0.15, omega: 1.0, phase: 1.5707963267948966}   # 0.15 cos(t)
  psi:   {type: step, value: 0.5, start: 2.0}
  z:     {type: ramp, slope: 0.1}   # m/s
