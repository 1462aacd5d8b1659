# Both evaluation backends on one small study: the same algorithm, seed and budget in-process and over DDS
# (plant and controller participants in lockstep, bit-identical to the in-process episode), so the two studies
# must give the same history. `pma optimize scenarios/campaigns/dds_check.yaml`
campaign:
  name: dds_check
  workers: 2
defaults:
  scenario: ../03_pma_reference_1.yaml
  algorithm: multistart_bfo
  seed: 1
  optimizer: {max_evaluations: 30}
studies:
  - name: check              # check-inproc, check-dds
    backend: [inproc, dds]
