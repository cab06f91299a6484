# Four short runs (CI's sweep, tests/test_sweep.py): one controller, two pushes a direction,
# ending 0.2 s after the pushed step's single support (or at a fall).
name: smoke
controllers:
  - name: zmp_separate
    scenario: diagrams/zmp_walking.yaml
    phase: !TimeInStep {}
samples: !Grid
  impulses: [2.0, 6.0]
  durations: [0.1]
  phases: [0.3]
directions: [forward, backward]
steps: [1]
steps_after_push: 0
settle_time: 0.2
seed: 0
