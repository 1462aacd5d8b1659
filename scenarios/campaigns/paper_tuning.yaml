# The shipped tuning campaign (`pma optimize scenarios/campaigns/paper_tuning.yaml`): every algorithm of
# `pma optimize` on the paper's PMA experiment (03_pma_reference_1, hand gains (1, 20, 100, 0.1), ISE 3.1028e-4),
# 300 episodes each, in the four gains' default log bounds (docs/math.md §6). The default strategy runs three seeds
# (its exploration is random); the NLopt solvers one (LN_SBPLX, LN_NELDERMEAD and GN_DIRECT_L do not use it).
# The schema is in optimizer/tuning/campaign_config.hpp.
campaign:
  name: paper_tuning
  workers: -1                # one local `pma worker` per hardware core
  concurrent_studies: 0      # all at once: the workers take requests from every study
  request_timeout: 30
  worker_timeout: 3
  capacity: 2
defaults:
  scenario: ../03_pma_reference_1.yaml
  backend: inproc
  seed: 1
  optimizer:
    max_evaluations: 300
    parameters:
      - {name: kp, min: 0.01, max: 100, log: true}
      - {name: ki, min: 0.1, max: 2000, log: true}
      - {name: k_alpha, min: 1, max: 1.0e4, log: true}
      - {name: k_beta, min: 1.0e-3, max: 10, log: true}
studies:
  - name: multistart_bfo     # multistart_bfo-s1, -s2, -s3
    algorithm: multistart_bfo
    seed: [1, 2, 3]
  - algorithm: bfo           # ids: the algorithm's name
  - algorithm: [LN_SBPLX, LN_NELDERMEAD, GN_DIRECT_L, GN_CRS2_LM, G_MLSL_LDS]
