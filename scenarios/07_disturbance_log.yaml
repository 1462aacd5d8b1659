# Experiment 7: disturbance case 2 (log), d_0 = 1.1, d_k = ln(d_{k-1}) over (1.74, 1.81), both axes.
# The sequence is 1.1, 0.0953, -2.35, then the log of a negative number (MATLAB goes complex): `abs` takes
# ln|d| (0.855, -0.157, -1.85); `strict` refuses the profile, naming step 178.
name: 07_disturbance_log
description: PMA on reference 1 with the log disturbance (case 2, abs semantics) over (1.74, 1.81)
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
  - profile: log
    window: [1.74, 1.81]
    window_mode: strict
    axes: [0, 1]
    initial: 1.1
    semantics: abs
