# case: a Python object tag that would run a command if loaded unsafely
version: 1
name: !!python/object/apply:os.system ['touch /tmp/btsmc-bad-input-pwned']
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: pid
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
