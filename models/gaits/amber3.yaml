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
- [0.03713259073265856, 8.037173936170554, -0.048398793734038305, 0.8415944967517722,
  -0.22314854678568957]
- [0.440775506156411, 6.924099887607707, -0.26168371046332667, -0.11738007814432837,
  -0.6471777539090445]
- [-4.74000818420355e-05, 7.489650942657722, -0.05750244249775814, -5.0, -0.007497981972840271]
- [0.08475201592614318, 7.338911384339898, -0.04656506434588557, 1.454853088796293,
  -0.18826840020367253]
- [0.30519972511547455, 7.846526080140217, -0.07284664874582931, 0.18790705922229384,
  -0.3051997251224112]
v_hip: 0.20769171550257295
p_hip_plus: -0.0916492711955016
step_time: 0.8463861259254594
step_length: 0.17460097969944866
hip_velocity_ratio: 0.6000000736407868
solver: snopt
solver_status: SNOPT info 1
cost: 0.06671191870627495
max_constraint_residual: 1.9365159542594768e-07
phzd_residual: 1.9365159542594768e-07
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
  major_iterations: 500
  optimality_tolerance: 0.0001
  feasibility_tolerance: 1.0e-06
