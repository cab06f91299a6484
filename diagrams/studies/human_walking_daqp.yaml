# STUDY (issue 12): human_walking.yaml with DAQP for the controller's QP (the lean tick's before/after bench: apps/bench_versions.py).
# Regenerate: python diagrams/studies/run_study.py diagrams/human_walking.yaml diagrams/studies/human_walking_daqp.yaml (README "Timing").
name: human_walking_daqp
model: package://drake_biped/amber3_human.urdf
duration: 19.0  # about 32 steps of the gait's 0.55 s
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/amber3_human.yaml
  switching:
    contact_force: 50.0
    early_fraction: 0.5
  zmp_margin: 0.01
controller:
  period: 0.001
  qp:
    solver: daqp
    epsilon: 50.0
    # V_dot <= -epsilon V as eq. (33) reads (not c3 epsilon): the hip recovers the velocity
    # each impact takes faster (diagrams/studies/human_walking_rate_theory.yaml)
    clf_rate: eq33
    min_normal_force: 20.0
    friction: 0.7
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.6
