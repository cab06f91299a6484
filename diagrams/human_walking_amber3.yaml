# Human-inspired walking of AMBER 3 (set A, 28.2 kg): the RES-CLF-QP with the
# mixed-relative-degree CLF tracks the hip velocity and the five CWF outputs of the committed PHZD
# gait (eqs. 5-7, 49-52), from the gait's post-impact state; 10 steps and more.
name: human_walking_amber3
model: package://drake_biped/amber3.urdf
duration: 10.0  # 12 steps of about 0.77 s (the gait's 0.76 s)
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/amber3.yaml
  switching:
    contact_force: 20.0
    early_fraction: 0.5
  zmp_margin: 0.01
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    # V_dot <= -epsilon V as eq. (33) reads (not c3 epsilon): the hip recovers the velocity
    # each impact takes faster (diagrams/studies/human_walking_rate_theory.yaml)
    clf_rate: eq33
    min_normal_force: 5.0
    friction: 0.7
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.45
