# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).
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
- [-0.15136613356378045, 7.1374110716476125, -0.14659038397126245, -0.7015183273659436,
  -0.2285501393703814]
- [0.4722675799535215, 8.136800238024076, -0.11776881991469319, -0.5716320190805156,
  -0.692541051606273]
- [-0.00025308229484782163, 9.513407801840058, -0.013787355207853208, -5.0, -0.026405583427443678]
- [-0.020044221062038462, 6.252110827051755, -0.03339101011050706, 2.1441238543744285,
  -0.13769627469851872]
- [0.19604479133906724, 8.47929670138789, -0.011372892828825296, 0.026401544968787327,
  -0.19604479133909875]
v_hip: 0.2
p_hip_plus: -0.023519451743297767
step_time: 0.7586546334870401
step_length: 0.15000000000002087
hip_velocity_ratio: 0.8000000000000823
solver: snopt
solver_status: SNOPT info 1
cost: 0.11999050368881817
max_constraint_residual: 1.9837465004002297e-12
phzd_residual: 1.9837465004002297e-12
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
  min_hip_velocity_ratio: [0.8]
  recovery_rate: 1.0
  v_hip_bounds: [0.2, 1.2]
  step_time_bounds: [0.3, 0.9]
  solver: snopt
  feasibility_solver: ipopt
  major_iterations: 500
  optimality_tolerance: 1.0e-07
  feasibility_tolerance: 1.0e-06
