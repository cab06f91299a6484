# The 100-step variant of diagrams/human_walking.yaml (issue 14, long walks): diagrams/studies/long_walks.py.
# The gait takes about 0.58 s a step on this controller (33 steps in 19 s): 59 s walks 100 and more.
# Human-inspired walking of AMBER 3 at human scale (set B, 79.8 kg): the RES-CLF-QP with the
# mixed-relative-degree CLF tracks the hip velocity and the five CWF outputs of the committed PHZD
# gait (eqs. 5-7, 49-52), from the gait's post-impact state; 30 steps and more.
name: human_walking_100
model: package://drake_biped/amber3_human.urdf
duration: 59.0  # about 100 steps of 0.58 s (the walk never stops: the measured steps count)
plant_config:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
task: !HumanWalking
  gait: models/gaits/amber3_human.yaml
  switching:
    contact_force: 50.0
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
    min_normal_force: 20.0
    friction: 0.7
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.6
