# The run monitor's A/B, human-inspired CLF-QP: 16 pushes on step 1 that fall or walk on (counted
# touchdowns; no stall among them); see monitor_ab_zmp.yaml.
name: monitor_ab_human
controllers:
  - name: clf_qp
    scenario: diagrams/nominal_clf_qp.yaml
    phase: !Rho {}
samples: !Grid
  impulses: [20.0, 60.0, 100.0, 150.0]
  durations: [0.05]
  phases: [0.0, 0.21]
directions: [forward, backward]
steps: [1]
steps_after_push: 1
settle_time: 0.1
seed: 0
