# case: waypoint times that do not increase
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  position:
    type: waypoints
    points: [[0, 0, 1], [1, 0, 1], [1, 1, 1]]
    times: [0, 2, 1]
  psi: {type: constant, value: 0.0}
