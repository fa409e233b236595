# The example PD controller beside BTSMC on vehicles 10 % lighter to 10 % heavier:
#   PYTHONPATH=examples/my_controller btsmc sweep examples/my_controller/pd_sweep.yaml --jobs 2
version: 1
name: pd-vs-btsmc-mass
description: The example PD controller and BTSMC on five vehicle masses
base: pd_step.yaml
overrides:
  duration: 2.0
grid:
  controller.type: [my_controller:PDController, btsmc]
  vehicle.mass_scale: [0.9, 0.95, 1.0, 1.05, 1.1]
