# Experiment 1 (docs/math.md §7): open loop, u = 0. The learned DS f_hat = A (xi - xi_a) converges to its own
# attractor xi_a = (0.6, 0.2), away from the target xi_f = (1, 0.6): final error |xi_a - xi_f| = 0.566.
name: 01_open_loop
description: Open loop on the learned DS; converges to xi_a, away from xi_f
h: 0.01
t_final: 3.0
xi0: [0.0, 0.0]
target: [1.0, 0.6]
plant:
  model: linear
  a: [[-2.0, 0.0], [0.0, -2.0]]
  attractor: [0.6, 0.2]
  mu: 1.0
reference:
  type: exact_ds          # reference "1": the exact DS f = A (xi - xi_f) rolled out with the same h
controller:
  type: open_loop
