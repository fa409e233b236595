# btsmc tune tune-rotors: the best pid parameters of 60 COMPLETE trials (budget 60), trial 55 (Optuna number 55)
# objective 0.04760852474076803: mean over 8 draws of rmse weighted phi=1 theta=1 psi=1 z=1; 0 of 8 draws lost or failed
# study tune-rotors/pid in sqlite:///logs/tune/tune-rotors.db; sampler tpe, seed 1
# 0 proposals the controller refused were not flown and not counted
# a scenario's controller.params takes this mapping as it is (docs/tuning.md)
kp: 461.2762333345189
ki: 603.0106938048498
kd: 42.10171780220718
