# STUDY (issue 12, G): zmp_walking.yaml with the separate planner's COM velocity observer (task.planner.com_velocity_time_constant 0.05 s).
# Regenerate: python apps/simulate.py --scenario diagrams/studies/zmp_walking_com_velocity_filter.yaml; python diagrams/studies/compare_records.py BEFORE AFTER (README "Reliability").
name: zmp_walking_com_velocity_filter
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
    com_velocity_time_constant: 0.05  # the one change: the planner's COM velocity observer
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false  # the default arrow scale dwarfs the robot
  publish_period: 0.04  # 25 frames a second keeps meshcat.html near 25 MB for the 38 s walk
metrics:
  fall_hip_height: 0.45
