# STUDY (issue 12): nominal_clf_k_qp.yaml with DAQP for the controller's QP (the tick's tail: diagrams/studies/tick_tail.py).
# Regenerate: python diagrams/studies/tick_tail.py (README "Timing").
# The nominal walk of the CLF-K-QP (Table 2, "Norm" row; eqs. 55-61): the CLF-QP of
# nominal_clf_qp.yaml with one more CLF block, on the centroidal angular momentum k, driven to R,
# the momentum of the ideal state on the PHZD surface at the current phase, with its own slack.
name: nominal_clf_k_qp_daqp
model: package://drake_biped/amber3_human.urdf
duration: 19.0  # about 32 steps of the gait's 0.55 s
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
  # V_k = (k - R)^2, V_k_dot <= -(gamma / epsilon) V_k + delta_2 (eqs. 55-56, 59): a smaller
  # epsilon asks for faster convergence; p_2 delta_2^2 in the cost (eq. 57; p_1 on the CWF
  # outputs' delta_1 is controller.qp.relaxation_weight). Chosen by measurement
  # (diagrams/studies/clf_k_nominal.py over diagrams/studies/clf_k_*.yaml, README "CLF-K-QP"):
  # epsilon 0.1 (10 /s) barely moves k from the plain CLF-QP's; 0.01 (100 /s) brings the
  # momentum error to 37 % of it for 1.2 mrad more torso error; 0.003 to 20 % for 1.6 mrad,
  # asking more of the QP. With p_2 = 1 the row is relaxed (delta_2 up to 4.8 (N m s)^2/s, the
  # momentum error at 79 %); with p_2 = 1e6 delta_2 stays below 0.001.
  angular_momentum:
    gamma: 1.0
    epsilon: 0.01
    relaxation_weight: 1000000.0
controller:
  period: 0.001
  qp:
    solver: daqp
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
