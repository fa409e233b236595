# Wind speed against the controllers: rotors_wind.yaml's step, turbulence and gust under a mean
# wind of 0, 3 and 6 m/s along x, for each of PID, SMC and BTSMC at their defaults, each mean
# with two turbulence seeds (docs/wind.md). The turbulence's scale lengths follow the mean wind's
# speed (the frozen field passes the vehicle at it).
#   btsmc sweep scenarios/sweeps/rotors_wind_speed.yaml
version: 1
name: rotors-wind-speed
description: rotors_wind under 0, 3 and 6 m/s of mean wind, PID, SMC and BTSMC, two seeds each
base: ../rotors_wind.yaml
grid:
  controller.type: [pid, smc, btsmc]
  wind.mean[0]: [0.0, 3.0, 6.0]
  seed: [1, 2]
