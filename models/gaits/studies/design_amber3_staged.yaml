# STUDY (issue 10): set A's design with the hip velocity ratio staged 0.5, 0.6, 0.7, 0.8: a cheaper gait
# (cost 0.1103, v_hip 0.206) whose path breaks when the cold start is perturbed by 1e-6 (README).
# Reproduce: python apps/optimize_gait.py --model package://drake_biped/amber3.urdf --design models/gaits/studies/design_amber3_staged.yaml --output models/gaits/studies/amber3_staged.yaml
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
