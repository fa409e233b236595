# The paper's step experiment (Section 4; docs/btsmc.md#section-4-experiments): Table 2, Figs 2-4.
# The paper's own setting: the analytic model (Eq. 13), ideal actuation (docs/model.md#actuation).
# `btsmc paper` runs it with all three controllers; --plant/--actuation/--controller override.
version: 1
name: paper-step
description: Paper step test (Table 2, Figs 2-4); 0.18, 0.10, 0.15 rad and 0.02 m from rest
duration: 20.0
timestep: 0.0001
plant: analytic
actuation: ideal
controller:
  type: btsmc
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}   # m (the paper prints "rad": docs/model.md#e22-z-step-unit)
