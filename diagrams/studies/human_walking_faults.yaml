# diagrams/human_walking.yaml for 3 s (about 5 steps) under sensor faults and failed solves (issue 14;
# tests/test_faults_walk.py): every key of the faults block, the ones not used at their neutral value.
# Human-inspired walking of AMBER 3 at human scale (set B, 79.8 kg): the RES-CLF-QP with the
# mixed-relative-degree CLF tracks the hip velocity and the five CWF outputs of the committed PHZD
# gait (eqs. 5-7, 49-52), from the gait's post-impact state; 30 steps and more.
name: human_walking_faults
model: package://drake_biped/amber3_human.urdf
duration: 3.0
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
    solver: clarabel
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
faults:
  seed: 0  # the run's only randomness
  torso_mass_error: 0.0  # the controller's model as the plant's
  com_offset_x: 0.0
  com_offset_z: 0.0
  velocity_noise: 0.05  # [rad/s] on each measured joint velocity
  delay_ticks: 1  # the controller sees the state one tick late
  nan_times: [1.5]  # [s] one NaN in the measured state
  nan_rate: 0.0
  ground_friction: 1.0  # the model's
  qp_failure_rate: 0.01  # 1 % of the solves fail: torques held, counted
