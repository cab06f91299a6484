# STUDY (issue 10): set A's gait with the hip velocity ratio staged 0.5 to 0.8
# (models/gaits/studies/design_amber3_staged.yaml). Otherwise human_walking_amber3.yaml.
# Regenerate: python apps/human_walking_figures.py --scenario diagrams/studies/human_walking_amber3_staged.yaml
name: human_walking_amber3_staged
model: package://drake_biped/amber3.urdf
duration: 10.0  # 13 steps of about 0.74 s (the gait's 0.73 s)
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/studies/amber3_staged.yaml
  switching:
    contact_force: 20.0
    early_fraction: 0.5
  zmp_margin: 0.01
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    # V_dot <= -epsilon V as eq. (33) reads (not c3 epsilon): the hip recovers the velocity
    # each impact takes faster (diagrams/studies/human_walking_rate_theory.yaml)
    clf_rate: eq33
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.45
