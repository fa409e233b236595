# Waypoints on MuJoCo with real rotor limits: a minimum-snap path (minsnap_trajectories) through
# five points 2 s apart, climbing and sinking on the way, flown by the position loop around the
# inner controller (docs/trajectories.md). Each controller flies it with its defaults
# (`--controller pid|smc|btsmc`).
version: 1
name: rotors-waypoints
description: a minimum-snap path through five waypoints in 8 s, then hover
duration: 12.0
timestep: 0.0001
control_period: 0.001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
initial_state: {z: 1.0}
references:
  position:
    type: waypoints
    points: [[0, 0, 1], [1, 0, 1.5], [1, 1, 1], [0, 1, 0.5], [0, 0, 1]]   # m
    times: [0, 2, 4, 6, 8]                                                # s
  psi: {type: constant, value: 0.0}
