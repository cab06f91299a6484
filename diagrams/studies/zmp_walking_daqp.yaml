# STUDY (issue 12): zmp_walking.yaml with DAQP for the controller's QP (the MPC keeps its own solver).
# Regenerate: python diagrams/studies/run_study.py diagrams/zmp_walking.yaml diagrams/studies/zmp_walking_daqp.yaml (README "Timing").
name: zmp_walking_daqp
model: package://drake_biped/amber3.urdf
duration: 38.0  # 1 s initial DS + 11 steps x (2 s SS + 1 s DS) + 4 s standing
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
initial_pose:
  hip_height: 0.83
  com_ahead_of_ankle: 0.0
task: !ZmpWalking
  gait:
    t_ss: 2.0
    t_ds: 1.0
    initial_ds: 1.0
    step_length: 0.10
    stride_height: 0.05
    num_steps: 10
    first_swing: right
    zmp_back: -0.035
    zmp_front: 0.135
    zmp_goal_offset: 0.05
  planner:
    dt: 0.1
    horizon_steps: 30
    terminal_constraints: false
    replan_period: 0.1
controller:
  period: 0.001
  qp:
    solver: daqp
    epsilon: 50.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false  # the default arrow scale dwarfs the robot
  publish_period: 0.04  # 25 frames a second keeps meshcat.html near 25 MB for the 38 s walk
metrics:
  fall_hip_height: 0.45
