# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).
model: package://drake_biped/amber3_human.urdf
model_fingerprint:
  ankle_height: 0.05
  heel: 0.1
  mass: 79.77612
  shin: 0.42
  thigh: 0.42
  toe: 0.2
stance: left
output_names: [stance_knee, swing_knee, torso, swing_slope, swing_foot]
alpha:
- [-0.0755517320547409, 9.528488423448707, -0.3378190904229522, -5.0, -0.1927813534848166]
- [0.5042956264993995, 11.751436194943565, -0.028609277190327152, -0.11909533015081614,
  -0.6855114574527942]
- [-0.007889819100203893, 0.5, -0.4602367598257543, -5.0, 0.010051911633116773]
- [-0.0183729986676348, 8.836464263034044, -0.06409002345581943, 3.141365819914986,
  -0.16874378180565333]
- [0.08989645402975051, 11.74109185658089, -0.01594103793867682, 0.3080304747194255,
  -0.08989645402976608]
v_hip: 0.5089503178325622
p_hip_plus: -0.13355165459184037
step_time: 0.5712340477018955
step_length: 0.2874160515729415
hip_velocity_ratio: 0.8500000002886194
solver: snopt
solver_status: SNOPT info 1
cost: 0.07909803388027369
max_constraint_residual: 3.895869427061882e-08
phzd_residual: 3.895869427061882e-08
human_fit: models/gaits/human_fit_amber3_human.yaml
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
  min_hip_velocity_ratio: [0.5, 0.6, 0.7, 0.75, 0.8, 0.85]
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  major_iterations: 500
  optimality_tolerance: 0.0001
  feasibility_tolerance: 1.0e-06
