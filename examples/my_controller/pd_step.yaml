# yaml-language-server: $schema=../../scenario.schema.json
# The paper's step references flown by the example's PD controller, named by module path:
#   PYTHONPATH=examples/my_controller btsmc run examples/my_controller/pd_step.yaml
# or, once the package is installed (pip install -e examples/my_controller), by its entry point:
#   type: pd
version: 1
name: pd-step
description: The example PD controller on the paper's step references (MuJoCo, rotor limits)
duration: 5.0
timestep: 0.0005
plant: mujoco
actuation: rotors
controller:
  type: my_controller:PDController
  params:
    kp: 64.0
    kd: {z: 12.0}
references:
  phi:   {type: step, value: 0.18}
  theta: {type: step, value: 0.10}
  psi:   {type: step, value: 0.15}
  z:     {type: step, value: 0.02}
