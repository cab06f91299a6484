# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).
# STUDY (issue 10): models/gaits/studies/design_amber3_staged.yaml (recovery rows, ratio staged 0.5 to 0.8): cheaper than the committed gait but its path breaks under 1e-6 perturbations of the cold start (README).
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
- [-0.08194461187045332, 16.324565720562482, -0.08219959399693207, -1.1235773701910337,
  -0.21664391221449414]
- [0.4501722479773828, 8.173467389824118, -0.12340292319407005, -0.2850444484145418,
  -0.677176238145083]
- [-3.052556053877989e-05, 8.657851757313722, -0.015704166914002088, -5.0, -0.012875896982703812]
- [0.05460795629738441, 7.954577869436232, -0.04496934093849878, 1.711211601831518,
  -0.17310587913852812]
- [0.2807137336689134, 8.941487053701996, -0.009398318661633506, 0.06852673334734297,
  -0.28071373366866326]
v_hip: 0.20630891359191147
p_hip_plus: -0.05518418743839422
step_time: 0.7343323004603546
step_length: 0.1499999999998273
hip_velocity_ratio: 0.7999999999994986
solver: snopt
solver_status: SNOPT info 1
cost: 0.11028007677597093
max_constraint_residual: 1.0369927139208812e-11
phzd_residual: 1.0369927139208812e-11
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
  min_step_length: 0.15
  min_hip_velocity_ratio: [0.5, 0.6, 0.7, 0.8]
  recovery_rate: 1.0
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  feasibility_solver: ipopt
  major_iterations: 500
  optimality_tolerance: 1.0e-07
  feasibility_tolerance: 1.0e-06
