# Experiment 5 (second half): the PMA with gains optimised for reference "1" (the exact DS of experiment 3).
# Found as for 05_pma_tuned_reference_2.yaml (multistart coordinate search in log space, seed 7, same bounds);
# again only K_p K_i (~71) is determined.
name: 05_pma_tuned_reference_1
description: PMA with ISE-optimised gains on reference 1 (exact DS)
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
  kp: 1.64757
  ki: 43.1064
  k_alpha: 285.12
  k_beta: 8.30496
