# Wind on MuJoCo with real rotor limits: the paper's step under a 3 m/s mean wind along x, moderate
# Dryden turbulence (MIL-F-8785C low altitude, at the 10 ft floor: sigma_u = sigma_v = 3.0 m/s,
# sigma_w = 1.5 m/s) and one 1-cos gust of 4 m/s along x at 5 s. The wind acts through the
# translational drag -K_fd (p' - w) (docs/model.md#wind, docs/wind.md). Each controller flies it
# with its defaults (the `rotors` tuning under `actuation: rotors`).
version: 1
name: rotors-wind
description: the paper's step on MuJoCo with rotors, in a 3 m/s wind with moderate turbulence and a gust
duration: 20.0
timestep: 0.0001
plant: mujoco
actuation: rotors
controller:
  type: btsmc
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}   # m
wind:
  mean: [3.0, 0.0, 0.0]                                  # m/s, world frame
  turbulence: {model: dryden, intensity: moderate}
  gusts: [{start: 5.0, duration: 1.0, amplitude: [4.0, 0.0, 0.0]}]   # m/s
