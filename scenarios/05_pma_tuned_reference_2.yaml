# Experiment 5 (first half): the PMA with gains optimised for reference "2" (the minimum-jerk curve of
# experiment 4), minimising the ISE as the paper does with BFO (docs/math.md §6).
# The gains come from a multistart coordinate search in log space (200 starts, seed 7) over
# K_p in [0.01, 100], K_i in [0.1, 2000], k_alpha in [1, 1e4], k_beta in [0.001, 10]. The landscape has a ridge:
# u = S U is proportional to K_p K_i, so only their product (~85.6) is determined. `pma optimize` on
# 04_pma_reference_2.yaml searches for them again (NLopt or the BFO-style search).
name: 05_pma_tuned_reference_2
description: PMA with ISE-optimised gains on reference 2 (minimum jerk over 2 s)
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
  kp: 10.618
  ki: 8.06007
  k_alpha: 234.989
  k_beta: 8.64124
