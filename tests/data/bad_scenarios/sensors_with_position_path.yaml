# case: sensors under a position path (not combined yet)
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  position: {type: hover, center: [0.0, 0.0, 1.0]}
  psi: {type: constant, value: 0.0}
sensors: {imu: {}, altimeter: {}, heading: {}}
