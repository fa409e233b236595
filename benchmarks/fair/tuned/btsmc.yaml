# btsmc tune tune-rotors: the best btsmc parameters of 60 COMPLETE trials (budget 60), trial 49 (Optuna number 64)
# objective 0.05291394796810141: mean over 8 draws of rmse weighted phi=1 theta=1 psi=1 z=1; 0 of 8 draws lost or failed
# study tune-rotors/btsmc in sqlite:///logs/tune/tune-rotors.db; sampler tpe, seed 1
# 15 proposals the controller refused were not flown and not counted
# a scenario's controller.params takes this mapping as it is (docs/tuning.md)
lambda: 0.6349413648633785
a: 5.698497392146556
b: 5.408792521085202
beta: 0.07827836074459131
k: 27.519468558504126
kappa: 0.057230627149676014
mu: 32.79456720658153
rho: 1.9760076202419548
gamma: 0.11231420387479198
sigma: 0.005283508126377749
boundary_layer: 0.32193759230237784
barrier_guard: 0.03522360309095809
rbf_nodes: 2
rbf_span: 2.450004746419233
rbf_width: 0.25415354867343726
