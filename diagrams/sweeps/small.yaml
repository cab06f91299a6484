# The small sweep behind the README's maps (24 runs per controller: what this
# session's shared 2 cores allowed): a grid of impulses and
# phases (the fraction of step 1's single support elapsed at the push), 0.1 s pushes, forward and
# backward; a run ends 0.5 s after the pushed step's single support (or at a fall).
name: small
controllers:
  - name: zmp_separate
    scenario: diagrams/zmp_walking.yaml
    phase: !TimeInStep {}
  - name: unified_qp
    scenario: diagrams/unified_qp.yaml
    phase: !TimeInStep {}
samples: !Grid
  impulses: [1.5, 3.0, 6.0, 9.0]
  durations: [0.1]
  phases: [0.1, 0.4, 0.7]
directions: [forward, backward]
steps: [1]
steps_after_push: 0
settle_time: 0.5
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
