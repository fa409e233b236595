# The three controllers on the same 20 perturbed vehicles (common random numbers: draw j is the
# same vehicle for every controller), on the paper's disturbed step test with the disturbances
# scaled x0.5, x1 and x2. 3 x 3 x 20 = 180 cases; box plots compare the controllers per channel.
version: 1
name: paper-step-controllers
description: BTSMC, SMC and PID on 20 perturbed vehicles and three disturbance levels
base: ../paper_step_disturbed.yaml
grid:
  controller.type: [btsmc, smc, pid]
  disturbance_scale: [0.5, 1.0, 2.0]
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.9, high: 1.1}
  vehicle.inertia_scale: {distribution: normal, mean: 1.0, std: 0.05}
samples: 20
seed: 7
