# Sweep throughput benchmark: scenarios/sweeps/paper_step_mass.yaml cut to 2 s per
# case (200 cases x 20,000 steps at 1e-4 s = 4,000,000 physics steps), BTSMC on the analytic
# plant as paper_step.yaml flies it. Run it batched (the default), on the pool and on a Dask
# LocalCluster:
#   btsmc sweep benchmarks/sweep_paper_step_2s.yaml --out /tmp/sweep-batch
#   btsmc sweep benchmarks/sweep_paper_step_2s.yaml --engine pool --out /tmp/sweep-pool
#   btsmc sweep benchmarks/sweep_paper_step_2s.yaml --engine dask --out /tmp/sweep-dask
version: 1
name: paper-step-mass-2s
description: paper_step_mass.yaml with duration 2 s (throughput benchmark)
base: ../scenarios/paper_step.yaml
overrides:
  duration: 2.0
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.inertia_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.drag_scale: {distribution: loguniform, low: 0.5, high: 2.0}
samples: 200
seed: 2025
