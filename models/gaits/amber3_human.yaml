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
- [-0.02856359452938584, 4.824604227299414, -0.3789550506641809, -5.0, -0.19489404007698635]
- [0.5006571714414505, 7.479776259517058, -0.05366135847175008, 0.0998086161724232,
  -0.6915118427367956]
- [-0.004773751523413767, 2.334028742464691, -0.20444635024353192, -3.9954875298052843,
  0.04004265877426331]
- [-0.004739451565031659, 6.00833935514283, -0.06845763416500834, 2.295174942783063,
  -0.19729904860187664]
- [0.14917650145953862, 7.4331234724535955, -0.055935428229987844, 0.29017637932575885,
  -0.14917650145984948]
v_hip: 0.36924760826945946
p_hip_plus: -0.1626105073020299
step_time: 0.9
step_length: 0.3283824028085179
hip_velocity_ratio: 0.6999999639217823
solver: snopt
solver_status: SNOPT info 1
cost: 0.05631493270771534
max_constraint_residual: 8.941363233150312e-07
phzd_residual: 8.941363233150312e-07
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
  min_hip_velocity_ratio: [0.5, 0.6, 0.7]
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  major_iterations: 500
  optimality_tolerance: 0.0001
  feasibility_tolerance: 1.0e-06
