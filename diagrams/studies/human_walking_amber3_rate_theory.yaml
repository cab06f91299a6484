# STUDY (issue 10): the CLF's decay rate c3 epsilon (clf_rate theory, 18.3 /s, the project's
# default) instead of eq. (33)'s epsilon (50 /s) (README, "Human-inspired walking: results").
# Otherwise human_walking_amber3.yaml.
# Regenerate: python apps/human_walking_figures.py --scenario diagrams/studies/human_walking_amber3_rate_theory.yaml
name: human_walking_amber3_rate_theory
model: package://drake_biped/amber3.urdf
duration: 10.0  # 12 steps of about 0.77 s (the gait's 0.76 s)
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/amber3.yaml
  switching:
    contact_force: 20.0
    early_fraction: 0.5
  zmp_margin: 0.01
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    clf_rate: theory
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.45
