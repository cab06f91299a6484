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
- [-0.05802095011571888, 9.624065898538344, -0.34302584180753826, -5.0, -0.19388925249176103]
- [0.5069887711265373, 12.210402437560578, -0.03159250227809777, -0.06437231801584058,
  -0.6844949453395268]
- [-0.0008209841657572344, 12.681510708770432, -0.0192133200603309, -5.0, 0.003959119251524317]
- [-0.021709990838278216, 9.099168643039416, -0.06235626951999695, 3.249007346415083,
  -0.16059223283399007]
- [0.09042291877830612, 12.203376354706275, -0.016562566383678274, 0.3257787686582074,
  -0.090422918778305]
v_hip: 0.5216784545737618
p_hip_plus: -0.1335920753984418
step_time: 0.5496219764671139
step_length: 0.2836634519622962
hip_velocity_ratio: 0.8500000000001797
solver: snopt
solver_status: SNOPT info 1
cost: 0.07809766927644343
max_constraint_residual: 3.874567333639334e-12
phzd_residual: 3.874567333639334e-12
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
  feasibility_solver: snopt
  major_iterations: 500
  optimality_tolerance: 1.0e-06
  feasibility_tolerance: 1.0e-06
