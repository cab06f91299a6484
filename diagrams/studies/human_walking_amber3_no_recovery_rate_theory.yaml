# STUDY (issue 10): set A's first gait (human_walking_amber3_no_recovery.yaml) with the CLF's
# decay rate c3 epsilon (clf_rate theory) instead of eq. (33)'s epsilon: the sole, not the rate,
# held that gait's hip back (README, "Human-inspired walking: results").
# Regenerate: python apps/human_walking_figures.py --scenario diagrams/studies/human_walking_amber3_no_recovery_rate_theory.yaml
name: human_walking_amber3_no_recovery_rate_theory
model: package://drake_biped/amber3.urdf
duration: 14.0  # 11 steps: they take 1.17 s, not the gait's 0.85 s
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/studies/amber3_no_recovery.yaml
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
