# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).
# STUDY (issue 10): set A's first gait, without recovery rows (models/gaits/design_amber3.yaml before recovery_rate): walks 27.8 % below v_hip (diagrams/studies/human_walking_amber3_no_recovery.yaml).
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
- [0.037139017848347645, 8.03702436199992, -0.04839714150158029, 0.8415649547369534,
  -0.22314428902230066]
- [0.4407893593069063, 6.923891300650489, -0.2616946853443295, -0.11739564529397527,
  -0.647177765813058]
- [-4.7047257590236344e-05, 7.4889994236789095, -0.057507797104360076, -5.0, -0.007507570120782072]
- [0.08475725232752415, 7.338730973029683, -0.04656664152770507, 1.454775764229161,
  -0.18827641580182405]
- [0.3052138808736784, 7.846343816559295, -0.07284568232088397, 0.18789277444148977,
  -0.305213880873726]
v_hip: 0.20769027919622127
p_hip_plus: -0.0916497764118918
step_time: 0.8464052971761797
step_length: 0.17460381851296145
hip_velocity_ratio: 0.6000000000140698
solver: snopt
solver_status: SNOPT info 1
cost: 0.0667119198457363
max_constraint_residual: 1.0128431426892348e-10
phzd_residual: 1.0128431426892348e-10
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
  min_hip_velocity_ratio: [0.5, 0.6]
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  feasibility_solver: ipopt
  major_iterations: 500
  optimality_tolerance: 1.0e-06
  feasibility_tolerance: 1.0e-06
