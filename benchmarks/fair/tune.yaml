# The bundled fair comparison, part 1 of 2: tune PID, SMC and BTSMC with the same budget on the
# paper's four experiments, flown on MuJoCo within the rotor limits (docs/fair.md#the-bundled-pair).
#   btsmc tune benchmarks/fair/tune.yaml    -> benchmarks/fair/tuned/{pid,smc,btsmc}.yaml
# then judge them on held-out draws with bench.yaml (its draws never share a seed with these:
# docs/fair.md#seed-streams).
#
# The choices, measured on this project's shared 2-core machine (docs/fair.md#the-bundled-pair):
# - timestep and control_period 1e-3 s instead of the scenarios' 1e-4 s: ten times fewer steps;
#   all twelve controller x experiment runs fly at 1e-3 s with the rotors' limits and lag.
# - a trial (one controller, `samples` draws on each of the 4 scenarios, 20 s each) costs about
#   4.8 CPU-seconds at samples 2; 60 trials x 3 controllers is about 860 CPU-seconds (about
#   7 minutes on two free cores); with the bench (about 10 minutes) about 17 of the 30 minutes.
# - the training draws are the bench's distributions (mass and inertia within +-10 %, the
#   Section 4 disturbances scaled by 0.5 to 1.5); the same draws for every trial and controller.
version: 1
name: tune-rotors
description: PID, SMC and BTSMC tuned with the same budget on the paper's four experiments, MuJoCo with rotor limits
controllers: [pid, smc, btsmc]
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
samples: 2
objective: {metric: rmse, weights: {phi: 1, theta: 1, psi: 1, z: 1}, aggregate: mean, lost_penalty: 10.0}
budget: {trials: 60}
sampler: tpe
seed: 1
