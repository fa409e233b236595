# case: a fraction where BTSMC wants a whole number of RBF nodes
version: 1
name: bad-case
duration: 1.0
timestep: 0.001
plant: analytic
controller:
  type: btsmc
  params: {rbf_nodes: 2.5}
references:
  phi:   {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi:   {type: constant, value: 0.0}
  z:     {type: constant, value: 0.0}
