# A figure-8 on MuJoCo with real rotor limits: the position loop (a PD on the position error with
# the path's acceleration fed forward, docs/trajectories.md) gives the inner controller its phi,
# theta and z references. The path: 1 m either side along x, 0.5 m along y, 8 s a loop, after
# 1 s of hover at the centre; the phase rate rises over the first loop. Each controller flies it
# with its defaults (`--controller pid|smc|btsmc`).
version: 1
name: rotors-figure8
description: a 2 m by 1 m figure-8, 8 s a loop, under the position loop
duration: 20.0
timestep: 0.0001
control_period: 0.001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
initial_state: {z: 1.0}
references:
  position:
    type: figure8
    center: [0.0, 0.0, 1.0]       # m
    size: [1.0, 0.5]              # m: half-extents along x and y
    period: 8.0                   # s, one loop
    start: 1.0                    # s, hover at the centre until then
  psi: {type: constant, value: 0.0}
position_controller:
  type: pid
  params: {kp: 4.0, kd: 4.0}
