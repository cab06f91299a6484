# STUDY (issue 15): no exact penalty, the source's p = 10 (raw delta) alone, 2 s; otherwise stand.yaml.
# Regenerate: python diagrams/studies/run_study.py diagrams/studies/stand_p_only.yaml (README).
name: stand_p_only
model: package://drake_biped/amber3.urdf
duration: 2.0
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
initial_pose:
  hip_height: 0.80
  com_ahead_of_ankle: 0.03
task: !Stand {}
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    exact_penalty: 0.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_period: 0.02
  publish_contacts: false  # the default arrow scale dwarfs the robot
metrics:
  fall_hip_height: 0.45
