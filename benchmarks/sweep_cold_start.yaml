# Cold-start benchmark (benchmarks/bench_cold_start.py): scenarios/sweeps/paper_step_mass.yaml
# cut to 120 cases of 4 s (120 x 40,000 steps at 1e-4 s = 4,800,000 physics steps), BTSMC on the
# analytic plant as paper_step.yaml flies it: the size of a first sweep after an install.
#   btsmc sweep benchmarks/sweep_cold_start.yaml --out /tmp/sweep-cold --no-plot
version: 1
name: paper-step-mass-cold-start
description: paper_step_mass.yaml with 120 cases of 4 s (cold-start benchmark)
base: ../scenarios/paper_step.yaml
overrides:
  duration: 4.0
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.inertia_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.drag_scale: {distribution: loguniform, low: 0.5, high: 2.0}
samples: 120
seed: 2025
