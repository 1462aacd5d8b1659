# Experiment 4: PMA tracking reference "2", a minimum-jerk point-to-point curve from xi_0 to xi_f over 2 s
# (zero velocity and acceleration at both ends), then holding xi_f. Same hand gains as experiment 3.
name: 04_pma_reference_2
description: PMA tracking reference 2 (minimum jerk over 2 s), gains (1, 20, 100, 0.1)
h: 0.01
t_final: 3.0
xi0: [0.0, 0.0]
target: [1.0, 0.6]
plant:
  model: linear
  a: [[-2.0, 0.0], [0.0, -2.0]]
  attractor: [0.6, 0.2]
reference:
  type: minimum_jerk
  duration: 2.0
controller:
  type: pma
  kp: 1.0
  ki: 20.0
  k_alpha: 100.0
  k_beta: 0.1
