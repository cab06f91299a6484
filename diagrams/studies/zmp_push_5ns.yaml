# Study (issue 13, diagrams/studies/zmp_push_limits.py): the separate ZMP walker of
# diagrams/zmp_walking.yaml, pushed forward with 5 N s (100 N for 0.05 s, the default sweep's
# first duration) at the torso at 0.2 of step 1's single support (t = 1.4 s); the walk's first
# 4.5 s (to 1.5 s after that single support, the sweep's end). Everything else as zmp_walking.yaml.
#   nice -n 10 .venv/bin/python apps/simulate.py --scenario diagrams/studies/zmp_push_5ns.yaml
name: zmp_push_5ns
model: package://drake_biped/amber3.urdf
duration: 4.5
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
    solver: clarabel
    epsilon: 50.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false  # the default arrow scale dwarfs the robot
  publish_period: 0.04
metrics:
  fall_hip_height: 0.45
push:
  force: 100.0
  duration: 0.05
  trigger: !AtTime {time: 1.4}
