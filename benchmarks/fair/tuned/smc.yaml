# btsmc tune tune-rotors: the best smc parameters of 60 COMPLETE trials (budget 60), trial 23 (Optuna number 23)
# objective 0.05273879477332738: mean over 8 draws of rmse weighted phi=1 theta=1 psi=1 z=1; 0 of 8 draws lost or failed
# study tune-rotors/smc in sqlite:///logs/tune/tune-rotors.db; sampler tpe, seed 1
# 0 proposals the controller refused were not flown and not counted
# a scenario's controller.params takes this mapping as it is (docs/tuning.md)
c: 15.291875808033431
k: 927.6765537580304
boundary_layer: 27.506487315834814
