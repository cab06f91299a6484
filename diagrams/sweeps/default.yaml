# The default push-robustness sweep (issue 13): 1056 runs per controller. A grid of 12 impulses
# x 11 phases (the fraction of the pushed step's single support elapsed at the push) x 2
# durations x 2 directions x 2 pushed steps; a run ends 1 s after the single support that
# follows the pushed step (or at a fall). The human-inspired controllers join with
# `phase: !Rho {}` (the push at their phase variable rho, eq. 50) as their scenarios land.
name: default
controllers:
  - name: zmp_separate
    scenario: diagrams/zmp_walking.yaml
    phase: !TimeInStep {}
  - name: unified_qp
    scenario: diagrams/unified_qp.yaml
    phase: !TimeInStep {}
samples: !Grid
  impulses: [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.5, 9.0, 10.5, 12.0]
  durations: [0.05, 0.2]
  phases: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
directions: [forward, backward]
steps: [1, 2]
steps_after_push: 1
settle_time: 1.0
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
