# The figure-8 (BTSMC under the position loop) over the loop's period and the vehicle's mass,
# on MuJoCo with real rotor limits; the controllers keep the nominal vehicle (Table 1), so the
# spread shows what a heavier or lighter vehicle and a faster loop cost in path error
# (docs/trajectories.md).
#   btsmc sweep scenarios/sweeps/rotors_figure8_period_mass.yaml --engine batch
#   btsmc sweep scenarios/sweeps/rotors_figure8_period_mass.yaml --engine pool
version: 1
name: rotors-figure8-period-mass
description: the figure-8 at 6, 8 and 12 s a loop on vehicles of 0.8, 1.0 and 1.2 times the mass
base: ../rotors_figure8.yaml
grid:
  references.position.period: [6.0, 8.0, 12.0]
  vehicle.mass_scale: [0.8, 1.0, 1.2]
controller_model: nominal
