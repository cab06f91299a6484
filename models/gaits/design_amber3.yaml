# Settings of apps/optimize_gait.py for amber3.urdf (drake_biped.human_inspired.gait_file.GaitDesignConfig).
# recovery_rate: at the post-impact hip velocity the step must let the hip accelerate at 1.0 v_hip
# per second with the CoP inside the sole (without it the heel bound held the hip back: 27.8 % slow,
# models/gaits/studies/amber3_no_recovery.yaml); steps of at least 0.15 m (0.1 m gives 0.106 m
# steps, studies/design_amber3_short_steps.yaml); one hip-velocity stage, 0.8 (staged from 0.5 the
# gait is cheaper but perturbed cold starts fail, studies/design_amber3_staged.yaml).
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
