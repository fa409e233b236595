# The bundled fair comparison, part 2 of 2: judge the tuned PID, SMC and BTSMC over 200
# held-out draws of each of the paper's four experiments, MuJoCo with rotor limits
# (docs/fair.md#the-bundled-pair).
#   btsmc tune benchmarks/fair/tune.yaml     (first: writes the tuned/*.yaml read below)
#   btsmc bench benchmarks/fair/bench.yaml   -> logs/bench/fair-rotors/
# Common random numbers: draw i is the same vehicle and disturbance scale for every controller;
# the bench's seeds never meet the tuning's (docs/fair.md#seed-streams).
#
# The choices, measured on this project's shared 2-core machine (docs/fair.md#the-bundled-pair):
# - the same overrides as tune.yaml: timestep and control_period 1e-3 s (the scenarios' own are
#   1e-4 s), which every controller flies on the four experiments within the rotor limits;
# - 200 draws per scenario: 4 x 3 x 200 = 2,400 draws of 20,000 steps, about 0.5 CPU-seconds
#   each on the batch engine (600 of them took 303 CPU-s), about 1,200 CPU-seconds: about 10
#   minutes on two free cores; with tune.yaml's 60 trials about 17 minutes in all.
version: 1
name: fair-rotors
description: Tuned PID, SMC and BTSMC over 200 held-out draws of the paper's four experiments, MuJoCo with rotor limits
controllers:
  pid:   {params: tuned/pid.yaml}
  smc:   {params: tuned/smc.yaml}
  btsmc: {params: tuned/btsmc.yaml}
scenarios:
  - ../../scenarios/paper_step.yaml
  - ../../scenarios/paper_sine.yaml
  - ../../scenarios/paper_step_disturbed.yaml
  - ../../scenarios/paper_sine_disturbed.yaml
overrides: {plant: mujoco, actuation: rotors, timestep: 0.001, control_period: 0.001}
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.9, high: 1.1}
  vehicle.inertia_scale: {distribution: uniform, low: 0.9, high: 1.1}
  disturbance_scale: {distribution: uniform, low: 0.5, high: 1.5}
samples: 200
seed: 2
baseline: pid
confidence: 0.95
