# Experiment 6: disturbance case 1 (linear), d_0 = 0.1, d_k = 0.1 + d_{k-1}, on both axes over the paper's window
# t_alpha < t_k < t_beta = (1.74, 1.81): for h = 0.01 the disturbed steps are k = 175..180 (docs/math.md §5).
# The PMA of experiment 3 rejects it after t_beta.
name: 06_disturbance_linear
description: PMA on reference 1 with the linear disturbance (case 1) over (1.74, 1.81)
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
  type: pma
  kp: 1.0
  ki: 20.0
  k_alpha: 100.0
  k_beta: 0.1
disturbances:
  - profile: linear
    window: [1.74, 1.81]
    window_mode: strict   # paper: t_alpha < t_k < t_beta; `inclusive` gives k = 174..181
    axes: [0, 1]
    initial: 0.1
    increment: 0.1
