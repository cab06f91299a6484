# STUDY: unified_qp.yaml with the MPC block re-planned every tick on the MPC's sample grid
# (task.mpc_on_grid): the first sample ends at the next grid point k dT (or the one after when
# that is under half a tick away), tau = that time less t, entering through the LIPM's A(tau),
# B(tau) (unified_qp.py, "On the sample grid"); at a grid point the QP is unified_qp.yaml's bit
# for bit. Studied as the fix of the QP's infeasibility after a push (README "The unified QP on
# the MPC's sample grid"; diagrams/studies/unified_infeasibility.py --walks --variants grid).
#   nice -n 10 .venv/bin/python apps/simulate.py --scenario diagrams/studies/unified_qp_grid.yaml
name: unified_qp_grid
model: package://drake_biped/amber3.urdf
duration: 38.0  # 1 s initial DS + 11 steps x (2 s SS + 1 s DS) + 4 s standing
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
initial_pose:
  hip_height: 0.83
  com_ahead_of_ankle: 0.0
task: !UnifiedZmpWalking
  synthesis_zmp: next_tick  # x_z = the LIPM's ZMP one tick ahead (unified_qp.py)
  mpc_on_grid: true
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
  publish_period: 0.04  # 25 frames a second keeps meshcat.html near 25 MB for the 38 s walk
metrics:
  fall_hip_height: 0.45
