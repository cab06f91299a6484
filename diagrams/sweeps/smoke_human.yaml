# Two short runs of the human-inspired controllers (CI's sweep on a local Ray instance,
# tests/test_sweep.py): the CLF-QP and the CLF-K-QP, each pushed forward with 20 N s (400 N x
# 0.05 s) at rho = 0.21 s on step 1 (after the first touchdown); a run ends 0.1 s after the
# touchdown that ends the pushed step (or at a fall).
name: smoke_human
controllers:
  - name: clf_qp
    scenario: diagrams/nominal_clf_qp.yaml
    phase: !Rho {}
    mark_chapter_push: true
  - name: clf_k_qp
    scenario: diagrams/nominal_clf_k_qp.yaml
    phase: !Rho {}
    mark_chapter_push: true
samples: !Grid
  impulses: [20.0]
  durations: [0.05]
  phases: [0.21]
directions: [forward]
steps: [1]
steps_after_push: 0
settle_time: 0.1
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
