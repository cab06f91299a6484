# 96 short runs of the human-inspired CLF-QP for diagrams/sweeps/measure_parallel.py on a
# longer sweep than parallel.yaml's 8 (issue 13's 1.8x goal "on a long sweep"): pushes of 10,
# 20 and 30 N s over 0.05 and 0.2 s at rho = 0.05, 0.1, 0.21 and 0.3 s on steps 1 and 2,
# forward and backward; a run ends 0.1 s after the touchdown that ends the pushed step. Each
# worker simulates the unpushed walk to steps 1 and 2 once (its checkpoints).
name: parallel_long
controllers:
  - name: clf_qp
    scenario: diagrams/nominal_clf_qp.yaml
    phase: !Rho {}
    mark_chapter_push: true
samples: !Grid
  impulses: [10.0, 20.0, 30.0]
  durations: [0.05, 0.2]
  phases: [0.05, 0.1, 0.21, 0.3]
directions: [forward, backward]
steps: [1, 2]
steps_after_push: 0
settle_time: 0.1
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
