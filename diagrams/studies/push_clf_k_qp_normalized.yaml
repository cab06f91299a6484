# push_clf_k_qp.yaml with the push at the other reading of the chapter's rho = 0.21, a phase
# normalized to the step: tau = 0.21 x the gait's 0.5496 s step = 0.1154 s (one field, the name).
# The chapter's push (Simulation Result, Table 2) on the CLF-K-QP (eqs. 55-61; set B, 79.8 kg):
# 700 N along +x (the walking direction) at the torso for 0.05 s (35 N s), when the phase
# rho(theta) = 0.21 on step 5 (after 5 touchdowns: the gait has settled, README "Human-inspired
# walking"). The walk is diagrams/nominal_clf_k_qp.yaml's (its CLF-K gains included); the
# push, duration and point are diagrams/push_clf_qp.yaml's; the run goes on for more than 10
# steps after the push.
#
# rho = 0.21 read as our tau in seconds: eq. (50)'s rho(theta) "is utilized as a time
# parameterization" of the CWFs (eq. 49 in t), i.e. (p_hip - p_hip^+) / v_hip [s], so the push
# comes 0.21 s into the step (38 % of the gait's 0.550 s). The other reading, a phase
# normalized to the step, would be tau = 0.21 x 0.550 = 0.115 s
# (diagrams/studies/push_clf_k_qp_normalized.yaml).
#
# The point of application: the torso's COM, 0.24 m above the hip along the torso
# (models/amber3_human.urdf): the chapter says only "at the torso".
name: push_clf_k_qp_normalized
model: package://drake_biped/amber3_human.urdf
duration: 10.5  # the push near 3.1 s, then about 12 steps of 0.57 s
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
  # epsilon asks for faster convergence; p_2 delta_2^2 in the cost (eq. 57). The gains of
  # diagrams/nominal_clf_k_qp.yaml (chosen there by measurement).
  angular_momentum:
    gamma: 1.0
    epsilon: 0.01
    relaxation_weight: 1000000.0
controller:
  period: 0.001
  qp:
    solver: clarabel
    epsilon: 50.0
    clf_rate: eq33
    min_normal_force: 20.0
    friction: 0.7
push:
  force: 700.0
  duration: 0.05
  height: 0.24
  trigger: !AtPhase {tau: 0.1154, step: 5}
visualization:
  publish_contacts: false
  publish_period: 0.04
metrics:
  fall_hip_height: 0.6
