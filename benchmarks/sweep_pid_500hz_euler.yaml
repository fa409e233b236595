# benchmarks/sweep_pid_500hz.yaml with `integrator: euler` (explicit Euler of all 12 states, one
# evaluation of Eq. 12 per step: crazyflow's default; docs/model.md#integrators), for
# benchmarks/bench_crazyflow.py's equal-integrator pair against crazyflow's Euler. 1,024 cases x
# 10,000 steps = 10,240,000 physics steps.
#   btsmc sweep benchmarks/sweep_pid_500hz_euler.yaml --out /tmp/sweep-500hz-euler
version: 1
name: pid-500hz-euler
description: PID on paper_step, analytic plant at 500 Hz with explicit Euler, 1,024 perturbed vehicles (throughput)
base: ../scenarios/paper_step.yaml
overrides:
  timestep: 0.002
  controller.type: pid
  integrator: euler
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.9, high: 1.1}
  vehicle.inertia_scale: {distribution: uniform, low: 0.9, high: 1.1}
samples: 1024
seed: 500
