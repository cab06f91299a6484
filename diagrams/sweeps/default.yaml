# The default push-robustness sweep (issue 13): 1056 runs per controller, all four walking
# controllers. Per controller a grid of 12 impulses x 11 phases x 2 durations x 2 directions x
# 2 pushed steps. Runs go coarse to fine (analysis/sweep.py sweep_runs: every 4th impulse and
# phase and the last ones first, for the first duration and step), so a sweep stopped early
# has a coarse map of the whole range; rerunning the same command resumes it.
#
# The ZMP walkers (28 kg AMBER 3, set A: 2 s single support + 1 s double support): the phase is
# the fraction of the pushed step's single support elapsed at the push; steps 1 and 2; a run
# ends 1.5 s after the pushed step's single support (through the 1 s double support and 0.5 s
# into the next single support; the small sweep's falls came 0.9 to 1.8 s after the push).
#
# The human-inspired CLF-QP and CLF-K-QP (79.8 kg, set B, 0.55 s steps): the phase is rho
# (eq. 50) in our tau, seconds into the step (diagrams/push_clf_qp.yaml: the chapter's rho =
# 0.21 read as 0.21 s), the push on step 5 (after 5 touchdowns, the gait settled, as
# push_clf_qp.yaml) and step 6; impulses up to 120 N s around the chapter's 35 N s (700 N x
# 0.05 s at rho = 0.21, marked on their maps); a run ends 0.3 s after the touchdown 2 steps
# after the pushed one's (about 1.4 s after the pushed step ends; push_bisection's falls came
# within 0.65 s of the push); a touchdown counts 0.2 s or more after the previous one, and a
# walk without those 3 touchdowns within 6 s of the push has stalled (a fall), as in
# diagrams/studies/push_bisection.py.
name: default
controllers:
  - name: zmp_separate
    scenario: diagrams/zmp_walking.yaml
    phase: !TimeInStep {}
  - name: unified_qp
    scenario: diagrams/unified_qp.yaml
    phase: !TimeInStep {}
  - name: clf_qp
    scenario: diagrams/nominal_clf_qp.yaml
    phase: !Rho {}
    samples: !Grid
      impulses: [5.0, 10.0, 20.0, 30.0, 35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 100.0, 120.0]
      durations: [0.05, 0.2]
      phases: [0.0, 0.05, 0.1, 0.15, 0.21, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
    steps: [5, 6]
    steps_after_push: 2
    settle_time: 0.3
    mark_chapter_push: true
  - name: clf_k_qp
    scenario: diagrams/nominal_clf_k_qp.yaml
    phase: !Rho {}
    samples: !Grid
      impulses: [5.0, 10.0, 20.0, 30.0, 35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 100.0, 120.0]
      durations: [0.05, 0.2]
      phases: [0.0, 0.05, 0.1, 0.15, 0.21, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
    steps: [5, 6]
    steps_after_push: 2
    settle_time: 0.3
    mark_chapter_push: true
samples: !Grid
  impulses: [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.5, 9.0, 10.5, 12.0]
  durations: [0.05, 0.2]
  phases: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
directions: [forward, backward]
steps: [1, 2]
steps_after_push: 0
settle_time: 1.5
seed: 0
chapter_push: {impulse: 35.0, phase: 0.21}
