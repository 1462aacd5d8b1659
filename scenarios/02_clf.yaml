# Experiment 2: Lyapunov (CLF) stabilisation of the learned DS to xi_f (Khansari-Zadeh & Billard).
# rho0 = 10, kappa0 = 10 (docs/math.md §4): with the defaults rho0 = 1, kappa0 = 0.1 rho vanishes like |e|^3 near
# xi_f and the run ends 0.54 away; with these V decreases at every step and the run ends ~3.4e-3 from xi_f.
name: 02_clf
description: CLF control of the learned DS; V decreases every step and xi reaches xi_f
h: 0.01
t_final: 3.0
xi0: [0.0, 0.0]
target: [1.0, 0.6]
plant:
  model: linear
  a: [[-2.0, 0.0], [0.0, -2.0]]
  attractor: [0.6, 0.2]
reference:
  type: exact_ds
controller:
  type: clf
  rho0: 10.0
  kappa0: 10.0
  p: [[1.0, 0.0], [0.0, 1.0]]
