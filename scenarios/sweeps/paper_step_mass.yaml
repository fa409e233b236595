# Monte Carlo over the vehicle: the paper's step test (BTSMC) on 200 vehicles whose mass,
# inertia and drag are drawn around Table 1 (docs/scenarios.md#sweep-files). The controller
# keeps its nominal model (Table 1), so the spread shows BTSMC's robustness to model error.
#   btsmc sweep scenarios/sweeps/paper_step_mass.yaml            # all cores
#   btsmc sweep scenarios/sweeps/paper_step_mass.yaml --cluster tcp://scheduler:8786
version: 1
name: paper-step-mass
description: BTSMC step test on 200 vehicles, mass/inertia +-20 %, drag x0.5..x2
base: ../paper_step.yaml
random:
  vehicle.mass_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.inertia_scale: {distribution: uniform, low: 0.8, high: 1.2}
  vehicle.drag_scale: {distribution: loguniform, low: 0.5, high: 2.0}
samples: 200
seed: 2025
controller_model: nominal
