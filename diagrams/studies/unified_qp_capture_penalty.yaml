# Study (diagrams/studies/unified_infeasibility.py): the unified QP of diagrams/unified_qp.yaml
# with the MPC's equality row (r = 0, the capture-point condition) priced by L1 slacks instead of
# hard: capture_penalty p = 1000 1/m, above the row's multiplier on the nominal walk (|lambda| <=
# 0.77 over its first 12 s: unified_infeasibility.py --multipliers), so the nominal solutions
# are the hard ones while the row is feasible (an exact penalty); after a
# push the plan comes as close to r = 0 as the ZMP bounds let it and the QP keeps solving.
# Everything else as unified_qp.yaml.
#   nice -n 10 .venv/bin/python apps/simulate.py --scenario diagrams/studies/unified_qp_capture_penalty.yaml
name: unified_qp_capture_penalty
model: package://drake_biped/amber3.urdf
duration: 38.0
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
initial_pose:
  hip_height: 0.83
  com_ahead_of_ankle: 0.0
task: !UnifiedZmpWalking
  synthesis_zmp: next_tick
  capture_penalty: 1000.0  # [1/m] (unified_qp.py, "The MPC's equality rows")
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
  mpc:
    dt: 0.1
    horizon_steps: 30
    terminal_constraints: false
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    torque_limit: 30.0
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_period: 0.04
metrics:
  fall_hip_height: 0.45
