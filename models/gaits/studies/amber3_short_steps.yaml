# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).
# STUDY (issue 10): models/gaits/studies/design_amber3_short_steps.yaml (recovery rows, ratio staged to 0.85, step >= 0.1 m).
model: package://drake_biped/amber3.urdf
model_fingerprint:
  ankle_height: 0.0508
  heel: 0.0508
  mass: 28.18104
  shin: 0.4064
  thigh: 0.4064
  toe: 0.1524
stance: left
output_names: [stance_knee, swing_knee, torso, swing_slope, swing_foot]
alpha:
- [-0.04944965966033112, 11.12205870750366, -0.14192861749969604, -0.47862918332906884,
  -0.22426523328133727]
- [0.44464840701256203, 11.474201800541906, -0.12814184113875912, -0.27236180380509306,
  -0.6697145009986958]
- [-0.0033349846049293788, 0.5, -0.17118194363883601, -5.0, -0.005312633847445071]
- [0.10291467562907476, 11.45149597205951, -0.03537814671366645, 1.4652621080840853,
  -0.19189308049149204]
- [0.17334040708966322, 12.027463103735442, -0.005253823313066759, 0.03187954904412045,
  -0.17334040708966322]
v_hip: 0.2
p_hip_plus: -0.03475944044237031
step_time: 0.5354054395727154
step_length: 0.10619334381622669
hip_velocity_ratio: 0.8499999999996729
solver: snopt
solver_status: SNOPT info 1
cost: 0.1119877945564637
max_constraint_residual: 4.8263615326504805e-12
phzd_residual: 4.8263615326504805e-12
human_fit: models/gaits/human_fit_amber3.yaml
design:
  stance: left
  path_samples: 21
  cost_samples: 26
  output_weights: [1.0, 1.0, 1.0, 1.0, 0.1]
  v_hip_weight: 0.0
  min_normal_force: 0.1
  friction: 0.7
  cop_margin: 0.01
  joint_margin: 0.02
  torque_fraction: 1.0
  clearance: 0.02
  min_guard_descent: 0.02
  min_step_length: 0.1
  min_hip_velocity_ratio: [0.5, 0.6, 0.7, 0.8, 0.85]
  recovery_rate: 1.0
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  feasibility_solver: ipopt
  major_iterations: 500
  optimality_tolerance: 1.0e-06
  feasibility_tolerance: 1.0e-06
