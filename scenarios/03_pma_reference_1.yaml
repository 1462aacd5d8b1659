# Experiment 3: PMA tracking reference "1" (the exact DS rolled out with h), the paper's sanity gains.
# docs/math.md §2: open-loop ISE 0.725; PMA (K_p, K_i, k_alpha, k_beta) = (1, 20, 100, 0.1) gives ISE ~3.1e-4.
name: 03_pma_reference_1
description: PMA tracking reference 1 (exact DS), gains (1, 20, 100, 0.1)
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
  decay_clock: step       # s_k = k (the paper); `time` is the author's code (k_beta' = k_beta h)
  integral: riemann
  measurement_delay: 0
