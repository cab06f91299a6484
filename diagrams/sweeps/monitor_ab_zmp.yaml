# The run monitor's A/B (run.RunMonitor with PushRules, which replaced sweep._RunMonitor): 16 pushes
# of the ZMP walker that fall (hip height, torso pitch) or walk on; rows identical before/after
# apart from wall_time (apps/push_map.py --sweep THIS --no-ray --results DIR/rows.csv in each tree).
name: monitor_ab_zmp
controllers:
  - name: zmp_separate
    scenario: diagrams/zmp_walking.yaml
    phase: !TimeInStep {}
samples: !Grid
  impulses: [2.0, 6.0, 10.0, 20.0]
  durations: [0.1]
  phases: [0.0, 0.5]
directions: [forward, backward]
steps: [1]
steps_after_push: 1
settle_time: 0.2
seed: 0
