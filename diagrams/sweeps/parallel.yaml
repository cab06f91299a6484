# Eight short runs of the human-inspired CLF-QP for diagrams/sweeps/measure_parallel.py (runs
# per hour with a plain loop, 1 and 2 Ray workers): pushes of 10 and 20 N s (0.05 s) at rho =
# 0.1 and 0.21 s on step 1, forward and backward; a run ends 0.1 s after the touchdown that ends
# the pushed step. Each worker simulates the unpushed walk to step 1 once (its checkpoint).
name: parallel
controllers:
  - name: clf_qp
    scenario: diagrams/nominal_clf_qp.yaml
    phase: !Rho {}
    mark_chapter_push: true
samples: !Grid
  impulses: [10.0, 20.0]
  durations: [0.05]
  phases: [0.1, 0.21]
directions: [forward, backward]
steps: [1]
steps_after_push: 0
settle_time: 0.1
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
