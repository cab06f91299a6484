# STUDY (issue 12): stand.yaml with DAQP for the controller's QP (the lean tick's before/after bench: apps/bench_versions.py).
# Regenerate: python diagrams/studies/run_study.py diagrams/stand.yaml diagrams/studies/stand_daqp.yaml (README "Timing").
name: stand_daqp
model: package://drake_biped/amber3.urdf
duration: 10.0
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
    solver: daqp
    epsilon: 50.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_period: 0.02
  publish_contacts: false  # the default arrow scale dwarfs the robot
metrics:
  fall_hip_height: 0.45
