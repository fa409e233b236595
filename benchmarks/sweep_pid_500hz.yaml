# The batch engine against crazyflow (benchmarks/bench_crazyflow.py): PID on the paper's step,
# the analytic plant at 500 Hz (timestep and control period 2 ms, RK4 by default), 20 s per
# case, on perturbed vehicles. 1,024 cases x 10,000 steps = 10,240,000 physics steps.
#   btsmc sweep benchmarks/sweep_pid_500hz.yaml --out /tmp/sweep-500hz
version: 1
name: pid-500hz
description: PID on paper_step, analytic plant at 500 Hz, 1,024 perturbed vehicles (throughput)
base: ../scenarios/paper_step.yaml
overrides:
  timestep: 0.002
  controller.type: pid
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.9, high: 1.1}
  vehicle.inertia_scale: {distribution: uniform, low: 0.9, high: 1.1}
samples: 1024
seed: 500
