"""Hand-made mutants of the ZMP half: each a plausible bug, one exact text substitution.

Each entry: (id, file, [(old, new), ...], what it breaks). The first (old, new) whose `old`
occurs exactly once in the file is applied (alternatives cover code that changed between the
versions scored); none found: the mutant does not apply to that version ("n/a"). Run with
run_mutants.py, never in the shared checkout.
"""

D = "drake_biped/"

MUTANTS = [
    # ---- clf.py -------------------------------------------------------------------------------
    (
        "clf_rate_c3",
        D + "control/clf.py",
        [
            ('"theory": c3 * epsilon', '"theory": c3'),
            ("self.rate = c3 * epsilon", "self.rate = c3"),
        ],
        "the rate c3 epsilon replaced by c3 (50-fold slower decay)",
    ),
    (
        "clf_LfV_PFt",
        D + "control/clf.py",
        [("self._PF = F.T @ self.P + self.P @ F", "self._PF = F @ self.P + self.P @ F.T")],
        "L_f V built from P F' instead of P F",
    ),
    (
        "clf_LgV_half",
        D + "control/clf.py",
        [("self._PG2 = 2.0 * self.P @ G", "self._PG2 = self.P @ G")],
        "L_g V without its factor 2",
    ),
    (
        "clf_eps_swapped",
        D + "control/clf.py",
        [
            (
                "np.concatenate([np.full(k, epsilon), np.ones(k)])",
                "np.concatenate([np.ones(k), np.full(k, epsilon)])",
            )
        ],
        "epsilon scaling on the velocity block instead of the position block",
    ),
    (
        "clf_norm_min_eig",
        D + "control/clf.py",
        [
            (
                "lambda_max = float(np.max(np.linalg.eigvalsh(self.P)))",
                "lambda_max = float(np.min(np.linalg.eigvalsh(self.P)))",
            ),
            (
                "self.normalization = 1.0 / float(np.max(np.linalg.eigvalsh(self.P)))",
                "self.normalization = 1.0 / float(np.min(np.linalg.eigvalsh(self.P)))",
            ),
        ],
        "the CLF row normalized by lambda_min instead of lambda_max",
    ),
    # ---- clf_qp.py ----------------------------------------------------------------------------
    (
        "qp_damping_sign",
        D + "control/clf_qp.py",
        [
            (
                "rhs[nv:, nu] = -(Jdv + contact_damping * (J @ snap.v))",
                "rhs[nv:, nu] = -(Jdv - contact_damping * (J @ snap.v))",
            )
        ],
        "the contact velocity damping with the wrong sign",
    ),
    (
        "qp_torque_rows_off_by_one",
        D + "control/clf_qp.py",
        [("A_in[2 : 2 + nu, :nu] = np.eye(nu)", "A_in[2 : 1 + nu, : nu - 1] = np.eye(nu - 1)")],
        "the torque rows off by one (the last actuator unbounded)",
    ),
    (
        "qp_ignores_fz_max",
        D + "control/clf_qp.py",
        [("        if fz_max:\n", "        if False:\n")],
        "the QP ignores the normal-force cap",
    ),
    (
        "qp_no_delta_nonneg",
        D + "control/clf_qp.py",
        [("A_in[1, -1], lb[1] = 1.0, 0.0", "A_in[1, -1], lb[1] = 1.0, -np.inf")],
        "the delta >= 0 row dropped",
    ),
    (
        "qp_delta_sign",
        D + "control/clf_qp.py",
        [("A_in[0, -1] = -1.0", "A_in[0, -1] = 1.0")],
        "the relaxation tightens the CLF row instead of relaxing it",
    ),
    (
        "qp_no_rate",
        D + "control/clf_qp.py",
        [("ub[0] = -c * (clf.rate * V + LfV + LgV @ L_f)", "ub[0] = -c * (LfV + LgV @ L_f)")],
        "the CLF row without the decay rate",
    ),
    (
        "qp_Lf_no_Jdot_v",
        D + "control/clf_qp.py",
        [
            (
                "L_f = outputs.J @ dyn.V_0 + outputs.Jdot_v - outputs.y_d_ddot",
                "L_f = outputs.J @ dyn.V_0 - outputs.y_d_ddot",
            )
        ],
        "the outputs' drift without Jdot v",
    ),
    (
        "qp_yd_ddot_sign",
        D + "control/clf_qp.py",
        [
            (
                "L_f = outputs.J @ dyn.V_0 + outputs.Jdot_v - outputs.y_d_ddot",
                "L_f = outputs.J @ dyn.V_0 + outputs.Jdot_v + outputs.y_d_ddot",
            )
        ],
        "the feed-forward acceleration with the wrong sign",
    ),
    (
        "qp_linear_cost_sign",
        D + "control/clf_qp.py",
        [("f[:nu] = 2.0 * (A.T @ L_f)", "f[:nu] = -2.0 * (A.T @ L_f)")],
        "the tracking cost's linear term with the wrong sign",
    ),
    (
        "qp_zmp_back_row",
        D + "control/clf_qp.py",
        [("[0.0, zmp_back, 1.0],", "[0.0, zmp_front, 1.0],")],
        "the back ZMP row uses the front bound",
    ),
    (
        "qp_zmp_front_row",
        D + "control/clf_qp.py",
        [("[0.0, -zmp_front, -1.0],", "[0.0, -zmp_back, -1.0],")],
        "the front ZMP row uses the back bound",
    ),
    (
        "qp_friction_sign",
        D + "control/clf_qp.py",
        [("[1.0, -friction, 0.0],", "[1.0, friction, 0.0],")],
        "the forward friction row with the wrong sign",
    ),
    (
        "qp_no_min_normal_force",
        D + "control/clf_qp.py",
        [("lb = np.array([-np.inf, min_normal_force,", "lb = np.array([-np.inf, -np.inf,")],
        "no minimum normal force",
    ),
    (
        "qp_fz_cap_loose",
        D + "control/clf_qp.py",
        [
            (
                "cap = max(fz_max.get(leg, np.inf), cfg.min_normal_force)",
                "cap = max(fz_max.get(leg, np.inf), cfg.min_normal_force) + 100.0",
            )
        ],
        "the normal-force cap 100 N too loose",
    ),
    (
        "qp_no_exact_penalty",
        D + "control/clf_qp.py",
        [
            ("config.exact_penalty * clf.max_multiplier / c", "0.0 * clf.max_multiplier / c"),
            ("f[-1] = cfg.relaxation_linear_weight", "f[-1] = 0.0"),
        ],
        "the exact penalty p_1 dropped",
    ),
    (
        "qp_kkt_sign",
        D + "control/clf_qp.py",
        [("kkt[:nv, nv:] = -J.T", "kkt[:nv, nv:] = J.T")],
        "the contact wrenches enter the dynamics with the wrong sign",
    ),
    # ---- lipm.py ------------------------------------------------------------------------------
    (
        "lipm_exact_B",
        D + "planning/lipm.py",
        [
            (
                "B = np.array([dt - sh / omega, 1.0 - ch, dt])",
                "B = np.array([dt - sh / omega, ch - 1.0, dt])",
            )
        ],
        "the exact discretization's velocity input column with the wrong sign",
    ),
    (
        "lipm_state_at_vel",
        D + "planning/lipm.py",
        [("vel = u + e0 * omega * sh + de0 * ch", "vel = u + e0 * omega * sh - de0 * ch")],
        "the continuous LIPM's velocity wrong",
    ),
    (
        "lipm_euler_sign",
        D + "planning/lipm.py",
        [("[w2dt, 1.0, -w2dt]", "[-w2dt, 1.0, w2dt]")],
        "Euler's LIPM with the pendulum upside down",
    ),
    # ---- lipm_mpc_problem.py ------------------------------------------------------------------
    (
        "mpc_capture_prev_duration",
        D + "planning/lipm_mpc_problem.py",
        [
            (
                "e = math.exp(-omega * phases[i].duration)",
                "e = math.exp(-omega * phases[i - 1].duration)",
            )
        ],
        "the capture-region recursion uses the previous phase's duration",
    ),
    (
        "mpc_dcm_sign",
        D + "planning/lipm_mpc_problem.py",
        [("c_xi = np.array([1.0, 1.0 / omega, 0.0])", "c_xi = np.array([1.0, -1.0 / omega, 0.0])")],
        "the terminal condition on the convergent mode instead of the capture point",
    ),
    (
        "mpc_bounds_forward_window",
        D + "planning/lipm_mpc_problem.py",
        [
            (
                "t_k - cfg.dt + _WINDOW_EPS, t_k + cfg.dt - _WINDOW_EPS",
                "t_k + _WINDOW_EPS, t_k + cfg.dt - _WINDOW_EPS",
            )
        ],
        "each sample's ZMP bound over the following interval only",
    ),
    (
        "mpc_terminal_goal",
        D + "planning/lipm_mpc_problem.py",
        [("com_goal - zeta_offset])", "-zeta_offset])")],
        "the terminal COM goal dropped",
    ),
    (
        "mpc_tracking_sign",
        D + "planning/lipm_mpc_problem.py",
        [("(zmp_offset - zmp_goal)", "(zmp_goal - zmp_offset)")],
        "the ZMP tracking term with the wrong sign",
    ),
    (
        "mpc_goal_first_sample",
        D + "planning/lipm_mpc_problem.py",
        [("com_goal = float(zmp_goal[-1])", "com_goal = float(zmp_goal[0])")],
        "the COM goal at the first sample instead of the horizon's end",
    ),
    # ---- lipm_mpc.py --------------------------------------------------------------------------
    (
        "plan_no_bound_check",
        D + "planning/lipm_mpc.py",
        [("if violation > cfg.bound_tolerance:", "if False:")],
        "the post-solve ZMP-bound check removed",
    ),
    (
        "plan_no_capture_check",
        D + "planning/lipm_mpc.py",
        [("if outside > cfg.capture_tolerance:", "if False:")],
        "the capture-region check removed",
    ),
    (
        "plan_nearest_sample",
        D + "planning/lipm_mpc.py",
        [("k = int(t_rel / dt)", "k = int(round(t_rel / dt))")],
        "plan interpolation from the nearest instead of the previous sample",
    ),
    (
        "plan_no_terminal_check",
        D + "planning/lipm_mpc.py",
        [("if terminal > cfg.terminal_tolerance:", "if False:")],
        "the terminal-residual check removed",
    ),
    (
        "closed_loop_second_input",
        D + "planning/lipm_mpc.py",
        [("inputs[i] = plan.U[0]", "inputs[i] = plan.U[1]")],
        "the closed loop applies the plan's second input",
    ),
    # ---- unified_qp.py ------------------------------------------------------------------------
    (
        "unified_no_com_bias",
        D + "control/unified_qp.py",
        [("(J_x @ dyn.V_0 + snap.com_Jdot_v[0]) / self.omega2", "(J_x @ dyn.V_0) / self.omega2")],
        "the synthesis equality without the COM bias acceleration Jdot v",
    ),
    (
        "unified_lead_is_h",
        D + "control/unified_qp.py",
        [
            (
                "A_eq[-1, y] = self.zmp_lead * self._T_inv[0]",
                "A_eq[-1, y] = self.control_period * self._T_inv[0]",
            )
        ],
        "the synthesis row always with the next_tick lead",
    ),
    (
        "unified_no_bound_check",
        D + "control/unified_qp.py",
        [
            (
                "ok = bool(np.all(X_z >= mpc.zmp_lo - tol) and np.all(X_z <= mpc.zmp_hi + tol))",
                "ok = True",
            )
        ],
        "the unified solution's ZMP-bound check removed",
    ),
    (
        "unified_next_state_lead",
        D + "control/unified_qp.py",
        [
            (
                "next_zmp_state=float(zmp_state + self.control_period * U[0])",
                "next_zmp_state=float(zmp_state + blocks.zmp_lead * U[0])",
            ),
            (
                "next_zmp_state=zmp_state + self.control_period * U_0",
                "next_zmp_state=zmp_state + blocks.zmp_lead * U_0",
            ),
        ],
        "the LIPM's ZMP advanced by the synthesis lead instead of one tick",
    ),
    (
        "unified_x0_no_velocity",
        D + "control/unified_qp.py",
        [
            (
                "x0 = np.array([snap.com[0], J_x @ snap.v, zmp_state])",
                "x0 = np.array([snap.com[0], 0.0 * (J_x @ snap.v), zmp_state])",
            )
        ],
        "the MPC's initial state without the COM velocity",
    ),
    # ---- robot_model.py, outputs.py -----------------------------------------------------------
    (
        "sole_pitch_no_torso",
        D + "control/robot_model.py",
        [
            (
                "pitch = q[self._torso_pitch_q] + q[hip] + q[knee] + q[ankle]",
                "pitch = q[hip] + q[knee] + q[ankle]",
            )
        ],
        "the sole pitch missing the torso pitch",
    ),
    (
        "swing_pitch_rate_sign",
        D + "control/outputs.py",
        [("signs = (1.0, 1.0, -1.0)", "signs = (1.0, 1.0, 1.0)")],
        "the swing-sole pitch rate with the wrong sign",
    ),
    # ---- metrics.py ---------------------------------------------------------------------------
    (
        "metrics_steps_anywhere",
        D + "analysis/metrics.py",
        [
            (
                "(np.abs(soles[:, i, 0] - step.x) < LANDING_TOLERANCE)",
                "(np.abs(soles[:, i, 0] - step.x) < 1e9)",
            )
        ],
        "steps counted wherever the foot lands",
    ),
    (
        "metrics_zmp_my_sign",
        D + "analysis/metrics.py",
        [
            (
                "zmp = (soles[:, :, 0] * fz - my).sum(axis=1) / total",
                "zmp = (soles[:, :, 0] * fz + my).sum(axis=1) / total",
            )
        ],
        "the measured ZMP with the wrong sign of My",
    ),
    (
        "metrics_polygon_heel",
        D + "analysis/metrics.py",
        [
            (
                "lo = np.where(in_contact, x - geometry.heel, np.inf).min(axis=1)",
                "lo = np.where(in_contact, x + geometry.heel, np.inf).min(axis=1)",
            )
        ],
        "the support polygon's heel on the wrong side",
    ),
    (
        "metrics_no_slip",
        D + "analysis/metrics.py",
        [("slip = max(slip, float(x.max() - x.min()))", "slip = max(slip, 0.0)")],
        "stance slip never measured",
    ),
    # ---- scenario.py --------------------------------------------------------------------------
    (
        "scenario_front_bound_unchecked",
        D + "tasks/registry.py",
        [
            (
                "if gait.zmp_back < back or gait.zmp_front > front:",
                "if gait.zmp_back < back:",
            )
        ],
        "the front ZMP bound not cross-checked",
    ),
    # ---- contact_mode.py ----------------------------------------------------------------------
    (
        "contact_early_reads_stance",
        D + "control/contact_mode.py",
        [
            (
                "on_ground is not None and on_ground[f] and progress",
                "on_ground is not None and on_ground[phase.stance[0]] and progress",
            )
        ],
        "the early-touchdown check reads the stance foot",
    ),
    (
        "contact_early_any_time",
        D + "control/contact_mode.py",
        [("and progress > config.early_fraction", "and progress > 0.0")],
        "an early touchdown accepted at any point of the swing",
    ),
    (
        "contact_no_unload",
        D + "control/contact_mode.py",
        [
            (
                "cap = _ramp((phase.t_end - t) / config.unload_time, min_normal_force, weight)",
                "cap = weight",
            )
        ],
        "the lifting foot is not unloaded",
    ),
    (
        "contact_reads_my",
        D + "control/contact_mode.py",
        [
            (
                "foot_wrench[3 * k + 1] > config.contact_force",
                "foot_wrench[3 * k + 2] > config.contact_force",
            )
        ],
        "on_ground reads My instead of Fz",
    ),
    (
        "contact_no_late_timeout",
        D + "control/contact_mode.py",
        [("if waiting and t - phase.t_start < config.late_timeout:", "if waiting:")],
        "a late touchdown is waited for forever",
    ),
    # ---- systems (controllers, planner, sensor) -----------------------------------------------
    (
        "controller_recaptures_com",
        D + "tasks/stand.py",
        [("    if np.isnan(x0):", "    if True:")],
        "the standing COM target re-captured every tick (drift never corrected)",
    ),
    (
        "planner_feeds_com_as_zmp",
        D + "systems/lipm_mpc_planner.py",
        [
            (
                "self._solve(t, np.array([com[0], com[1], zmp]), guess, state)",
                "self._solve(t, np.array([com[0], com[1], com[0]]), guess, state)",
            )
        ],
        "the planner feeds the COM back as the ZMP",
    ),
    (
        "sensor_my_sign",
        D + "systems/foot_wrench_sensor.py",
        [
            ("moment_y = r[2] * f[0] - r[0] * f[2]", "moment_y = r[0] * f[2] - r[2] * f[0]"),
            (
                "moment_y = (z - sole[1]) * fx - (x - sole[0]) * fz",
                "moment_y = (x - sole[0]) * fz - (z - sole[1]) * fx",
            ),
        ],
        "the foot sensor's My with the wrong sign",
    ),
    # ---- compare.py ---------------------------------------------------------------------------
    (
        "chatter_no_mean_removed",
        D + "analysis/compare.py",
        [("residual = u[half : len(u) - half] - smooth", "residual = u[half : len(u) - half]")],
        "chatter measured on the torques, not on their deviation from the moving average",
    ),
    (
        "chatter_steady_all",
        D + "analysis/compare.py",
        [("return near == 0", "return near >= 0")],
        "per-phase chatter keeps the windows across a contact switch",
    ),
]

# Written after the tests of issue 15 were (not aimed at by any of them): an estimate of how
# well the suite catches bugs nobody listed. Run with run_mutants.py --set new.
NEW_MUTANTS = [
    (
        "clf_multiplier_half",
        D + "control/clf.py",
        [("return 2.0 * float(eta0 @ M @ eta0", "return 1.0 * float(eta0 @ M @ eta0")],
        "the exact penalty's multiplier halved",
    ),
    (
        "clf_multiplier_line",
        D + "control/clf.py",
        [("w = np.array([-n[1], n[0]])", "w = np.array([n[1], n[0]])")],
        "the multiplier maximized along the wrong line",
    ),
    (
        "qp_bias_sign",
        D + "control/clf_qp.py",
        [("    rhs[:nv, nu] = -snap.bias\n", "    rhs[:nv, nu] = snap.bias\n")],
        "the bias forces with the wrong sign in the contact dynamics",
    ),
    (
        "qp_no_torque_regularization",
        D + "control/clf_qp.py",
        [
            (
                "H[:nu, :nu] = 2.0 * (A.T @ A) + self._torque_regularization",
                "H[:nu, :nu] = 2.0 * (A.T @ A)",
            )
        ],
        "no torque regularization",
    ),
    (
        "qp_backward_friction_sign",
        D + "control/clf_qp.py",
        [("[-1.0, -friction, 0.0],", "[-1.0, friction, 0.0],")],
        "the backward friction row with the wrong sign",
    ),
    (
        "mpc_discount_off_by_one",
        D + "planning/lipm_mpc_problem.py",
        [("self.discount = lam ** (-n)", "self.discount = lam ** (-(n - 1))")],
        "the capture-point row's discount off by one sample",
    ),
    (
        "mpc_source_w3_is_w2",
        D + "planning/lipm_mpc_problem.py",
        [("cfg.w3 * (s.B_v.T @ vel_offset)", "cfg.w2 * (s.B_v.T @ vel_offset)")],
        "the source cost's velocity term weighted by w2 in f",
    ),
    (
        "unified_source_keeps_lipm_zmp",
        D + "control/unified_qp.py",
        [
            (
                'return float(snap.com[0]) if self.synthesis_zmp == "source" else zmp_state',
                "return zmp_state",
            )
        ],
        "the source reading keeps the LIPM's own ZMP state",
    ),
    (
        "unified_source_lead_h",
        D + "control/unified_qp.py",
        [('"source": SOURCE_ZMP_LEAD,', '"source": control_period,')],
        "the source reading with a lead of one tick",
    ),
    (
        "metrics_zmp_without_weight",
        D + "analysis/metrics.py",
        [("zmp[total < CONTACT_FORCE] = np.nan", "zmp[total < 0.0] = np.nan")],
        "a ZMP reported while the robot is in the air",
    ),
    (
        "contact_late_press_up",
        D + "control/contact_mode.py",
        [
            (
                "p = np.array([phase.landing_x, -config.late_press_depth, 0.0])",
                "p = np.array([phase.landing_x, config.late_press_depth, 0.0])",
            )
        ],
        "a late swing foot aims above the ground",
    ),
    (
        "lipm_exact_A",
        D + "planning/lipm.py",
        [
            (
                "[[ch, sh / omega, 1.0 - ch], [omega * sh, ch, -omega * sh]",
                "[[ch, sh / omega, ch - 1.0], [omega * sh, ch, -omega * sh]",
            )
        ],
        "the exact discretization's ZMP column of x_c with the wrong sign",
    ),
    (
        "scenario_replan_unchecked",
        D + "tasks/registry.py",
        [
            (
                "if not task.planner.replan_period > 0:",
                "if False:",
            )
        ],
        "a non-positive re-plan period accepted",
    ),
    (
        "compare_no_failure_cut",
        D + "analysis/compare.py",
        [
            (
                'end = int(failed[0]) if len(failed) and s.get("fell") else len(log.t)',
                "end = len(log.t)",
            )
        ],
        "torque measures over the held ticks after a failure",
    ),
]

# ---- the same bugs after the controller-core refactor (issue 9) -------------------------------
# The code moved (control/, planning/, tasks/, analysis/) and some lines were rewritten; these
# anchors express each listed bug again on the new code: (file, [(old, new), ...]) added to the
# mutant's alternatives (the file replaced when the bug now lives in another module).
PORTED = {
    "clf_eps_swapped": (
        D + "control/clf.py",
        [
            (
                "np.concatenate([np.ones(k1), np.full(k2, epsilon), np.ones(k2)])",
                "np.concatenate([np.ones(k1), np.ones(k2), np.full(k2, epsilon)])",
            )
        ],
    ),
    "qp_torque_rows_off_by_one": (
        D + "control/clf_qp.py",
        [
            (
                'A_in[torque, layout["u"]] = np.eye(nu)',
                'A_in[torque, layout["u"]] = np.diag(np.r_[np.ones(nu - 1), 0.0])',
            )
        ],
    ),
    "qp_ignores_fz_max": (
        D + "control/clf_qp.py",
        [("        if problem.fz_max:\n", "        if False:\n")],
    ),
    "qp_no_delta_nonneg": (
        D + "control/clf_qp.py",
        [("A_in[r, col], lb[r] = 1.0, 0.0", "A_in[r, col], lb[r] = 1.0, -np.inf")],
    ),
    "qp_delta_sign": (
        D + "control/clf_qp.py",
        [("A_in[r, col] = -1.0  # a u - slack", "A_in[r, col] = 1.0  # a u - slack")],
    ),
    "qp_no_rate": (
        D + "control/clf_qp.py",
        [("ub=-c * (clf.rate * V + LfV + LgV @ L_f),", "ub=-c * (LfV + LgV @ L_f),")],
    ),
    # L_f = J V_0 + bias now; the bias of a time-target output is built in outputs.py.
    "qp_Lf_no_Jdot_v": (
        D + "control/outputs.py",
        [
            ("self._bias[d, i] = Jdot_v - target[2]", "self._bias[d, i] = -target[2]"),
            ("self._bias[i] = Jdot_v - target[2]", "self._bias[i] = -target[2]"),  # lean tick
        ],
    ),
    "qp_yd_ddot_sign": (
        D + "control/outputs.py",
        [
            ("self._bias[d, i] = Jdot_v - target[2]", "self._bias[d, i] = Jdot_v + target[2]"),
            ("self._bias[i] = Jdot_v - target[2]", "self._bias[i] = Jdot_v + target[2]"),
        ],
    ),
    "qp_linear_cost_sign": (
        D + "control/clf_qp.py",
        [("f_u=2.0 * (A.T @ L_f),", "f_u=-2.0 * (A.T @ L_f),")],
    ),
    "qp_fz_cap_loose": (
        D + "control/clf_qp.py",
        [
            (
                "cap = max(problem.fz_max.get(leg, np.inf), cfg.min_normal_force)",
                "cap = max(problem.fz_max.get(leg, np.inf), cfg.min_normal_force) + 100.0",
            )
        ],
    ),
    # The regularization is the Hessian's initial value now; the CLF rows add to it.
    "qp_no_torque_regularization": (
        D + "control/clf_qp.py",
        [("H[u, u] = self._torque_regularization", "H[u, u] = 0.0")],
    ),
    "metrics_zmp_without_weight": (
        D + "analysis/metrics.py",
        [("zmp[total < contact_force] = np.nan", "zmp[total < 0.0] = np.nan")],
    ),
}


def _ported(mutants):
    out = []
    for mid, file, subs, what in mutants:
        if mid in PORTED:
            new_file, new_subs = PORTED[mid]
            subs = (subs if new_file == file else []) + new_subs
            file = new_file
        out.append((mid, file, subs, what))
    return out


MUTANTS = _ported(MUTANTS)
NEW_MUTANTS = _ported(NEW_MUTANTS)

# ---- the session of 2026-12-16 evening (engineer C's commits 0e0b9fb, 89bef85, 840eb12,
# 879617f, 66d79f8): the one run monitor, compare_runs on human walks, the unsigned-exponent
# hint, figure decimation. Run with run_mutants.py --set session (--first-only: the likeliest
# test files alone).
SESSION_MUTANTS = [
    # ---- run.py: RunMonitor and PushRules -------------------------------------------------------
    (
        "rm_min_step_strict",
        D + "run.py",
        [
            (
                "if started and t - self._last >= rules.min_step_time:",
                "if started and t - self._last > rules.min_step_time:",
            )
        ],
        "a touchdown exactly min_step_time after the previous rise not counted",
    ),
    (
        "rm_touchdown_before_push",
        D + "run.py",
        [
            (
                "if started and t - self._last >= rules.min_step_time:",
                "if t - self._last >= rules.min_step_time:",
            )
        ],
        "touchdowns counted before the push",
    ),
    (
        "rm_last_only_counted",
        D + "run.py",
        [
            (
                "                self.touchdowns += 1\n            self._last = t\n",
                "                self.touchdowns += 1\n                self._last = t\n",
            )
        ],
        "a rise too soon after the last (a double detection) does not restart the clock",
    ),
    (
        "rm_done_off_by_one",
        D + "run.py",
        [
            (
                "if self._done_at is None and self.touchdowns >= rules.touchdowns:",
                "if self._done_at is None and self.touchdowns > rules.touchdowns:",
            )
        ],
        "the run ends one touchdown late",
    ),
    (
        "rm_settle_ignored",
        D + "run.py",
        [
            (
                "if t >= self._done_at + rules.settle_time - 0.5",
                "if t >= self._done_at - 0.5",
            )
        ],
        "the run ends at the last touchdown, settle_time ignored",
    ),
    (
        "rm_torso_before_push",
        D + "run.py",
        [
            (
                "if started and t >= start and abs(q[self._pitch]) > rules.fall_torso_angle:",
                "if abs(q[self._pitch]) > rules.fall_torso_angle:",
            )
        ],
        "the torso rule checked before the push",
    ),
    (
        "rm_torso_never",
        D + "run.py",
        [
            (
                "abs(q[self._pitch]) > rules.fall_torso_angle:",
                "abs(q[self._base_z]) > rules.fall_torso_angle:",
            )
        ],
        "the torso rule reads the hip height instead of the pitch",
    ),
    (
        "rm_stall_from_zero",
        D + "run.py",
        [
            (
                "elif started and t > start + rules.stall_time:",
                "elif started and t > rules.stall_time:",
            )
        ],
        "the stall limit counted from t = 0 instead of the push",
    ),
    (
        "rm_stall_doubled",
        D + "run.py",
        [
            (
                "elif started and t > start + rules.stall_time:",
                "elif started and t > start + 2 * rules.stall_time:",
            )
        ],
        "the stall limit twice as long",
    ),
    (
        "rm_unpushed_at_step",
        D + "run.py",
        [("if not started and count > rules.step:", "if not started and count >= rules.step:")],
        "a walk ends unpushed as its count reaches the pushed step",
    ),
    (
        "rm_until_step_late",
        D + "run.py",
        [
            (
                "self.reached = self._steps_counted(root_context) >= rules.step",
                "self.reached = self._steps_counted(root_context) > rules.step",
            )
        ],
        "the checkpoint's walk goes one step past the pushed step",
    ),
    (
        "rm_last_rise_ignored",
        D + "run.py",
        [
            (
                "self._count, self._last, self._done_at = None, push.last_rise, None",
                "self._count, self._last, self._done_at = None, -math.inf, None",
            )
        ],
        "a checkpoint's last rise forgotten (a double detection right after it counted)",
    ),
    (
        "rm_other_contacts_one_free",
        D + "run.py",
        [("            if others > 0:\n", "            if others > 1:\n")],
        "one contact off the soles is not a fall",
    ),
    # ---- sweep.py, push_bisection.py: the rules they pass ---------------------------------------
    (
        "sweep_needed_off_by_one",
        D + "analysis/sweep.py",
        [("needed = 1 + self.steps_after_push", "needed = self.steps_after_push")],
        "a sweep's run ends one touchdown early (the pushed step's end counted as a step after)",
    ),
    (
        "bisect_touchdowns_off_by_one",
        D + "analysis/push_bisection.py",
        [
            (
                "touchdowns=1 + self.steps_after,  # the first ends the pushed step",
                "touchdowns=self.steps_after,",
            )
        ],
        "a bisection trial ends one touchdown early",
    ),
    # ---- run_agreement.py -----------------------------------------------------------------------
    (
        "ra_fell_equal",
        D + "analysis/run_agreement.py",
        [("not (a.fell or b.fell)", "a.fell == b.fell")],
        "two walks that both fell agree",
    ),
    (
        "ra_steps_within_tolerance",
        D + "analysis/run_agreement.py",
        [("ok = x == y if figure.exact else relative <= rtol", "ok = relative <= rtol")],
        "a step count compared within the tolerance (100 vs 101 steps agree)",
    ),
    (
        "ra_peak_torque_min",
        D + "analysis/run_agreement.py",
        [
            (
                'max(metrics["peak_torque_Nm"].values())',
                'min(metrics["peak_torque_Nm"].values())',
            )
        ],
        "the peak torque of the least loaded joint compared",
    ),
    (
        "ra_steps_any_change",
        D + "analysis/run_agreement.py",
        [("np.count_nonzero(np.diff(steps) > 0)", "np.count_nonzero(np.diff(steps) != 0)")],
        "a fall of the step count (a reset) counted as a step",
    ),
    (
        "ra_steps_last_value",
        D + "analysis/run_agreement.py",
        [("return int(np.count_nonzero(np.diff(steps) > 0))", "return int(steps[-1])")],
        "the steps a walk counted read as the log's last count (a count that starts above 0)",
    ),
    # ---- scenario.py: the unsigned-exponent hint ------------------------------------------------
    (
        "sc_hint_for_any_number_text",
        D + "scenario.py",
        [
            (
                'if not math.isfinite(number) or "e" not in value.lower():',
                "if not math.isfinite(number):",
            )
        ],
        "the exponent hint on quoted numbers without an exponent ('1.5')",
    ),
    (
        "sc_hint_upper_case",
        D + "scenario.py",
        [('"e" not in value.lower()', '"e" not in value')],
        "no hint for 1.0E6",
    ),
    (
        "sc_hint_for_ints",
        D + "scenario.py",
        [
            (
                '+ (_unsigned_exponent_hint(value) if field_type is float else "")',
                "+ _unsigned_exponent_hint(value)",
            )
        ],
        "an int field's error suggests a float",
    ),
    (
        "sc_int_accepted_as_float_refused",
        D + "scenario.py",
        [
            (
                "ok = isinstance(value, (int, float)) and not isinstance(value, bool)",
                "ok = isinstance(value, float)",
            )
        ],
        "a float field written as an integer (duration: 3) refused",
    ),
    # ---- figures.py: decimation -----------------------------------------------------------------
    (
        "fig_drop_max",
        D + "analysis/figures.py",
        [("np.stack([low, high, gap], axis=1)", "np.stack([low, low, gap], axis=1)")],
        "a run's maximum dropped",
    ),
    (
        "fig_drop_nan",
        D + "analysis/figures.py",
        [
            (
                "gap = np.where(nan.any(axis=1), np.argmax(nan, axis=1), low)",
                "gap = low",
            )
        ],
        "a NaN gap drawn through",
    ),
    (
        "fig_last_run_dropped",
        D + "analysis/figures.py",
        [("    runs = -(-n // k)\n    y_runs", "    runs = n // k\n    y_runs")],
        "the last, shorter run of samples dropped (the line ends early)",
    ),
    (
        "fig_band_nan_spreads",
        D + "analysis/figures.py",
        [
            (
                "low = np.where(np.isnan(runs_of(lo)), np.inf, runs_of(lo)).min(axis=1)",
                "low = runs_of(lo).min(axis=1)",
            )
        ],
        "one NaN sample blanks a band's whole run",
    ),
    (
        "fig_band_ends_at_start",
        D + "analysis/figures.py",
        [("t[np.minimum(first + k - 1, n - 1)]", "t[np.minimum(first + 1, n - 1)]")],
        "a band's run held over its first two samples only",
    ),
]

# ---- the compiled numeric core (engineer B's 7a5c685: control/compiled.py and its glue in
# clf_qp.py and qp.py), 2026-12-22. Run with run_mutants.py --set compiled --first-only.
C = D + "control/compiled.py"
COMPILED_MUTANTS = [
    # ---- the KKT system of eq. (34) ------------------------------------------------------------
    (
        "cc_kkt_wrench_sign",
        C,
        [("kkt[i, nv + j] = -J[j, i]", "kkt[i, nv + j] = J[j, i]")],
        "the contact wrenches enter the dynamics with the wrong sign (+J' in the KKT block)",
    ),
    (
        "cc_kkt_damping_sign",
        C,
        [("rhs[nv + i, nu] = s * -kd - Jdv[i]", "rhs[nv + i, nu] = s * kd - Jdv[i]")],
        "the contact velocity damping with the wrong sign",
    ),
    (
        "cc_kkt_lu_in_place",
        C,
        [("return _solve(lu, sol, ints, ipiv)", "return _solve(kkt, sol, ints, ipiv)")],
        "LU factors written over the KKT matrix (the least-squares fallback solves the factors)",
    ),
    (
        "cc_lapack_info_ignored",
        C,
        [
            (
                "        if ints[2] != 0:\n            return False\n",
                "",
            ),
            ("return ints[2] == 0 and _all_finite(b)", "return _all_finite(b)"),
        ],
        "dgesv's info > 0 (an exactly singular U) ignored",
    ),
    (
        "cc_lapack_finite_unchecked",
        C,
        [
            (
                "                if not np.isfinite(b[i, j]):\n                    return False",
                "                if np.isnan(b[i, j]):\n                    return False",
            ),
            (
                "            if not np.isfinite(b[i, j]):\n                return False",
                "            if np.isnan(b[i, j]):\n                return False",
            ),
        ],
        "an infinite KKT solution accepted (only NaN sends it to least squares)",
    ),
    (
        "cc_kkt_c_order",
        C,
        [('KKT_ORDER = "F" if HAVE_LAPACK else "C"', 'KKT_ORDER = "C"')],
        "C-ordered arrays handed to LAPACK (the transposed system solved)",
    ),
    (
        "cc_singular_returns_gesv",
        D + "control/clf_qp.py",
        [
            (
                "return np.linalg.lstsq(self.kkt, self.rhs, rcond=None)[0]",
                "return sol",
            )
        ],
        "a singular KKT system returns dgesv's output instead of the least-squares solution",
    ),
    # ---- the output CLF's row and cost -----------------------------------------------------------
    (
        "cc_clf_bias_sign",
        C,
        [("AL[i, nu] += bias_e[i]", "AL[i, nu] -= bias_e[i]")],
        "L_f = J_e V_0 - bias_e (the outputs' drift with the wrong sign)",
    ),
    (
        "cc_clf_diag_skipped",
        C,
        [("for j in range(i, nu + 1):", "for j in range(i + 1, nu + 1):")],
        "the tracking Hessian's diagonal never written (off by one: stale from the last tick)",
    ),
    (
        "cc_clf_row_unnormalized",
        C,
        [("a[i] = c * g[i]", "a[i] = g[i]")],
        "the CLF row's a without the normalization its bound has",
    ),
    (
        "cc_clf_LgV_Lf_off_by_one",
        C,
        [("LfV + g[nu])", "LfV + g[nu - 1])")],
        "the bound takes L_g V A's last torque column instead of L_g V L_f (off by one)",
    ),
    # ---- the wrench rows -----------------------------------------------------------------------
    (
        "cc_wrench_cap_wrong_sole",
        C,
        [("(caps[i // per] if i % per == 0", "(caps[0] if i % per == 0")],
        "the first sole's normal-force cap on both soles",
    ),
    (
        "cc_wrench_cap_wrong_row",
        C,
        [("if i % per == 0 else ubw[i]", "if i % per == 1 else ubw[i]")],
        "the normal-force cap on each sole's second row",
    ),
    (
        "cc_caps_stale",
        D + "control/clf_qp.py",
        [("        else:\n            caps[:] = np.inf\n", "")],
        "the caps of a tick with fz_max kept on the next ticks without (stale workspace)",
    ),
    (
        "cc_views_of_another_mode",
        D + "control/clf_qp.py",
        [
            (
                "H_uu, f_u, a_clf, A_w, lb_w, ub_w, caps = self._views[stance]",
                "H_uu, f_u, a_clf, A_w, lb_w, ub_w, caps = self._views[self.modes[0]]",
            )
        ],
        "the kernels write into the first contact mode's arrays (views keyed wrong)",
    ),
    # ---- DAQP's scaling ------------------------------------------------------------------------
    (
        "cc_scale_last_column_stale",
        C,
        [
            (
                "    for i in range(n):\n        x = np.sqrt(H[i, i])",
                "    for i in range(n - 1):\n        x = np.sqrt(H[i, i])",
            )
        ],
        "the last column's scale never updated (off by one: the previous QP's, or 1)",
    ),
    (
        "cc_scale_bounds_unscaled",
        C,
        [("lbs[i] = lb[i] / s", "lbs[i] = lb[i]")],
        "a row's lower bound not divided by the row's norm",
    ),
    (
        "cc_scale_zero_row_nan",
        C,
        [("        if s == 0.0:\n            s = 1.0\n", "")],
        "a zero row divided by its zero norm",
    ),
    # ---- DAQP's C call and its glue --------------------------------------------------------------
    (
        "cc_daqp_bounds_swapped",
        C,
        [
            (
                "pp[5], pp[6], pp[7], pp[8] = ub.ctypes.data, lb.ctypes.data,",
                "pp[5], pp[6], pp[7], pp[8] = lb.ctypes.data, ub.ctypes.data,",
            )
        ],
        "DAQP's upper and lower bounds swapped",
    ),
    (
        "cc_daqp_no_warm_start",
        C,
        [("        if warm:  # the initial", "        if False:  # the initial")],
        "the warm start dropped (DAQP always starts from an empty active set)",
    ),
    (
        "cc_daqp_sense_stale",
        C,
        [("sense[i] = sense0[i]  # DAQP", "sense[i] = sense[i]  # DAQP")],
        "DAQP's active-set marks of the last solve kept in sense (stale workspace)",
    ),
    (
        "cc_daqp_nonfinite_ok",
        C,
        [("return ri[8] if finite else min(ri[8], 0), ri[9]", "return ri[8], ri[9]")],
        "a non-finite x reported with DAQP's exit flag (no fallback on NaN)",
    ),
    (
        "cc_fallback_not_on_zero",
        D + "control/qp.py",
        [("        if exitflag < 1:\n", "        if exitflag < 0:\n")],
        "exit flag 0 (a non-finite x) not sent to the fallback",
    ),
    (
        "cc_daqp_warm_not_kept",
        D + "control/qp.py",
        [
            (
                "exitflag, start)\n        self._guess = x\n",
                "exitflag, start)\n",
            )
        ],
        "DAQP's solution not kept as the next solve's warm start",
    ),
    (
        "cc_daqp_settings_ignored",
        D + "control/qp.py",
        [
            (
                "if compiled.HAVE_DAQP and not self._daqp_settings",
                "if compiled.HAVE_DAQP",
            )
        ],
        "the compiled call used with the caller's DAQP settings (they are ignored)",
    ),
    # ---- the unified QP's kernels (control/compiled_unified.py, 2026-12-25) -------------------
    (
        "cu_no_com_bias",
        D + "control/compiled_unified.py",
        [("x_c - zmp_state - (s + jdot_v_x) / omega2", "x_c - zmp_state - s / omega2")],
        "the synthesis equality without the COM bias acceleration Jdot v",
    ),
    (
        "cu_x0_no_velocity",
        D + "control/compiled_unified.py",
        [
            (
                "x0[0], x0[1], x0[2] = x_c, jx_v, zmp_state",
                "x0[0], x0[1], x0[2] = x_c, 0.0, zmp_state",
            )
        ],
        "the MPC's initial state without the COM velocity",
    ),
    (
        "cu_no_bound_check",
        D + "control/compiled_unified.py",
        [
            (
                "inside = inside and X_z >= zmp_lo[i] - tol and X_z <= zmp_hi[i] + tol",
                "inside = inside and X_z >= zmp_lo[i] - tol",
            )
        ],
        "the unified solution's check misses a plan past the ZMP's upper bound",
    ),
    (
        "cu_reference_no_smoothstep",
        D + "control/compiled_unified.py",
        [("(zmp_ends[i + 1] - z0) * (s * s * (3.0 - 2.0 * s))", "(zmp_ends[i + 1] - z0) * s")],
        "the desired ZMP linear, not the smoothstep, in double support",
    ),
    (
        "cu_tail_shifted",
        D + "control/compiled_unified.py",
        [("tail += tail_weights[k] * refs[n + k]", "tail += tail_weights[k] * refs[n + k - 1]")],
        "the DCM tail's reference one sample early (r = 0's target)",
    ),
    (
        "cu_slack_cost_lost",
        D + "control/compiled_unified.py",
        [("f[here[k]] = clf_f[there[k]]", "f[here[k]] = 0.0")],
        "the CLF slack's exact penalty (its linear cost) dropped from the unified QP",
    ),
]

# ---- helper M (2026-12-25): today's compiled kernels -------------------------------------------
PD = D + "control/planar_dynamics.py"
HC = D + "human_inspired/compiled.py"
TK = D + "control/tick_kernels.py"
KERNEL_MUTANTS = [
    (
        "pd_reflected_inertia_lost",
        PD,
        [("M[k_v, k_v] = inertia + links_f[k, REFLECTED]", "M[k_v, k_v] = inertia")],
        "the revolute joints' actuator reflected inertia left out of M's diagonal",
    ),
    (
        "pd_gravity_sign",
        PD,
        [
            (
                "bias[k_v] = dx * work[k, W_N] - dx * (hz * gx - hx * gz)",
                "bias[k_v] = dx * work[k, W_N] + dx * (hz * gx - hx * gz)",
            )
        ],
        "the revolute joints' gravity torque with the wrong sign (H = C v + tau_g)",
    ),
    (
        "pd_central_inertia_lost",
        PD,
        [
            (
                "work[k, W_I] = f[I_YY] + mass * (ex * ex + ez * ez)",
                "work[k, W_I] = mass * (ex * ex + ez * ez)",
            )
        ],
        "each body's rotational inertia about its COM dropped (point masses)",
    ),
    (
        "pd_sole_centripetal_lost",
        PD,
        [("Jdv[3 * i] = work[b, W_AX] - w_b * w_b * rx", "Jdv[3 * i] = work[b, W_AX]")],
        "the sole's Jdot v misses the centripetal term -w^2 r along x (a dropped rate term)",
    ),
    (
        "pd_com_jacobian_sign",
        PD,
        [
            (
                "J_com_t[k_v, 0], J_com_t[k_v, 1] = dx * hz / total, -dx * hx / total",
                "J_com_t[k_v, 0], J_com_t[k_v, 1] = dx * hz / total, dx * hx / total",
            )
        ],
        "the COM Jacobian's z row of a revolute joint with the wrong sign",
    ),
    (
        "pd_moment_transport_lost",
        PD,
        [
            (
                "work[p, W_N] += work[k, W_N] + oz * fx - ox * fz",
                "work[p, W_N] += work[k, W_N]",
            )
        ],
        "a subtree's rate of momentum moved to the parent's joint without its moment arm",
    ),
    (
        "hc_target_accel_sign",
        HC,
        [("bias[r] = 0.0 - d2 * td2", "bias[r] = 0.0 + d2 * td2")],
        "the CWF targets' acceleration y_d'' tau_dot^2 enters the bias with the wrong sign",
    ),
    (
        "hc_phase_rate_lost",
        HC,
        [("Jij = rows[r + 1, j] - d1 * rows[1, j]", "Jij = rows[r + 1, j]")],
        "J_e = C2 without -y_d' J_tau (the phase's rate term dropped)",
    ),
    (
        "hc_ideal_no_stance_x",
        HC,
        [("    x[base_x] += sole_x\n", "")],
        "the ideal state's base x not moved to the stance sole",
    ),
    (
        "hc_momentum_lever_sign",
        HC,
        [
            (
                "a = -M[2, j] - (r_z * M[0, j] - r_x * M[1, j])",
                "a = -M[2, j] - (r_z * M[0, j] + r_x * M[1, j])",
            )
        ],
        "A_k's lever arm r x p with the wrong sign on r_x",
    ),
    (
        "hc_clfk_no_target_rate",
        HC,
        [("- two_e * (s + bias_k - R_dot)", "- two_e * (s + bias_k)")],
        "the CLF-K row's bound misses the target's rate R_dot",
    ),
    (
        "tk_sole_pitch_sign_row",
        TK,
        [("sign = -1.0 if r == 2 else 1.0", "sign = -1.0 if r == 1 else 1.0")],
        "the sign flip of the sole's pitch (about -y) put on its z row",
    ),
    (
        "tk_rate_last_row_kept",
        TK,
        [
            (
                "    for i in range(k):\n        e2_dot[i] -= rate[i]",
                "    for i in range(k - 1):\n        e2_dot[i] -= rate[i]",
            )
        ],
        "the last output's target rate not subtracted from e2_dot (off by one)",
    ),
    (
        "tk_limit_margin_sign",
        TK,
        [("abs(u[i]) - (limits[i] - margin) >= 0.0", "abs(u[i]) - (limits[i] + margin) >= 0.0")],
        "the torque-limit test's margin added, not subtracted",
    ),
    (
        "tk_tracking_active_offset",
        TK,
        [
            (
                "values[2 * num_tracked + start + i] = 1.0",
                "values[2 * num_tracked + i] = 1.0",
            )
        ],
        "output_tracking's active flags ignore the stack's start",
    ),
    (
        "tk_finite_last_skipped",
        TK,
        [
            (
                "    for i in range(x.shape[0]):\n        if not np",
                "    for i in range(x.shape[0] - 1):\n        if not np",
            )
        ],
        "the finite check skips the state's last entry",
    ),
    (
        "pd_sole_pitch_sign",
        PD,
        [("poses[i, 2] = -(phi + soles_f[i, 0])", "poses[i, 2] = phi + soles_f[i, 0]")],
        "the sole's pitch about +y, not -y",
    ),
    (
        "pd_com_no_base_shift",
        PD,
        [("com[0] = jx + hx / mass + shift_x", "com[0] = jx + hx / mass")],
        "the COM's x without the base's translation (the distance walked dropped)",
    ),
    (
        "hc_ideal_rate_past_step",
        HC,
        [("slope * tau_dot if 0.0 <= tau <= step_time else 0.0", "slope * tau_dot")],
        "R_dot not held at 0 outside the step (the targets move past the guard)",
    ),
    (
        "tk_relaxed_flag_without_ok",
        TK,
        [("diag[9] = 1.0 if ok and at_limit else 0.0", "diag[9] = 1.0 if at_limit else 0.0")],
        "relaxed_at_torque_limit set on a failed QP",
    ),
]

# ---- session 2026-12-25: this session's new code (helper M) --------------------------------
CM = D + "control/contact_mode.py"
CQ = D + "control/clf_qp.py"
CU = D + "control/compiled_unified.py"
UQ = D + "control/unified_qp.py"
RM = D + "control/robot_model.py"
QPF = D + "control/qp.py"
QC = D + "systems/qp_controller.py"
LP = D + "systems/lipm_mpc_planner.py"
SESSION2_MUTANTS = [
    # ---- contact_mode.walk_contact (the contact decision and the swing target, compiled)
    (
        "wc_stance_is_swing_leg",
        CM,
        [
            (
                "_swinging(out, 2 - f, f, False, confirmed_step, touchdown_time)",
                "_swinging(out, 1 + f, f, False, confirmed_step, touchdown_time)",
            )
        ],
        "single support's stance code names the swing leg (STANCES' 1 + index of the wrong leg)",
    ),
    (
        "wc_late_press_above",
        CM,
        [("out[OUT_TARGET + 1] = -params[PRESS]", "out[OUT_TARGET + 1] = params[PRESS]")],
        "a late swing foot aims above the ground instead of pressed into it",
    ),
    (
        "wc_phase_bisect_left",
        CM,
        [("        if t < phases[mid, T_START]:", "        if t <= phases[mid, T_START]:")],
        "the phase lookup is bisect_left: at a phase's exact start, the previous phase",
    ),
    (
        "wc_late_touchdown_at_start",
        CM,
        [("touchdown_time = t if measured else t0", "touchdown_time = t0")],
        "a measured (late) touchdown's load ramp starts at the phase's start, not when seen",
    ),
    (
        "wc_swing_velocity_per_phase",
        CM,
        [("target[3] = dx * dbx / duration", "target[3] = dx * dbx")],
        "the swing x velocity per unit phase (ds), not per second (ds / duration dropped)",
    ),
    (
        "wc_caps_stale",
        CM,
        [("    out[OUT_CAPS], out[OUT_CAPS + 1] = np.inf, np.inf\n", "")],
        "the caps not reset each call: the last call's caps stay in the reused output",
    ),
    (
        "wc_target_stale",
        CM,
        [("    out[OUT_TARGET:] = 0.0\n", "")],
        "the target not reset each call: a late foot keeps the last swing's v and a",
    ),
    # ---- clf_qp.ClfQp.assemble's fused path, compiled.clf_assemble
    (
        "ca_fused_with_more_terms",
        CQ,
        [("if len(self.terms) == 1:", "if len(self.terms) >= 1:")],
        "the fused path taken with further CLF terms too (the CLF-K-QP's angular momentum dropped)",
    ),
    (
        "ca_caps_stale",
        CQ,
        [("            caps[:] = np.inf\n", "            pass\n")],
        "without fz_max the last tick's Fz caps stay in the wrench rows",
    ),
    (
        "ca_rate_c_swapped",
        D + "control/compiled.py",
        [
            (
                "V, bound = output_clf(Je, bias_e, eta, sol[:nv], P, PF, PG2, rate, c, reg,",
                "V, bound = output_clf(Je, bias_e, eta, sol[:nv], P, PF, PG2, c, rate, reg,",
            )
        ],
        "clf_assemble passes the CLF's rate and normalization c swapped",
    ),
    # ---- PlanarTree.views, RobotModel.evaluate(reuse=True)
    (
        "pv_J_com_C_order",
        D + "control/planar_dynamics.py",
        [('J_com.reshape((2, nv), order="F")', "J_com.reshape((2, nv))")],
        "views' J_com read in C order from the kernel's transposed (Fortran) block",
    ),
    (
        "rm_always_reused",
        RM,
        [("        if reuse:\n", "        if True:\n")],
        "every snapshot is the model's one reused snapshot (an earlier one changes under you)",
    ),
    (
        "rm_pitch_rate_from_q",
        RM,
        [
            (
                "state.item(self.indices.nq + self._torso_pitch_v)",
                "state.item(self._torso_pitch_v)",
            )
        ],
        "the torso pitch rate read from q's block of the state, not v's",
    ),
    # ---- compiled_unified.grid_maps, UnifiedQp's on-grid glue
    (
        "gm_discount_inverted",
        CU,
        [
            (
                "d = discount_rest / (a00 + a01 * omega)",
                "d = discount_rest * (a00 + a01 * omega)",
            )
        ],
        "the first sample's discount multiplied by lam(tau) instead of divided",
    ),
    (
        "gm_rate_weight_inverse",
        CU,
        [
            (
                "T_inv[0, 0] * T_inv[0, 0] * (scale - 1.0)",
                "T_inv[0, 0] * T_inv[0, 0] * (1.0 / scale - 1.0)",
            )
        ],
        "the first input's cost weighted by dT / tau where tau / dT is meant (tau vs dT)",
    ),
    (
        "gm_T_unscaled",
        CU,
        [("T[0, j] = scale * T_inv[0, j]", "T[0, j] = T_inv[0, j]")],
        "T(tau)'s first row not scaled by dT / tau (the split and synthesis lead on dT)",
    ),
    (
        "gm_zoh_b0_sign",
        CU,
        [
            (
                "b0, b1, b2 = tau - sh / omega, 1.0 - ch, tau",
                "b0, b1, b2 = sh / omega - tau, 1.0 - ch, tau",
            )
        ],
        "the zero-order hold's B(tau) position entry with the wrong sign",
    ),
    (
        "uq_grid_restore_dropped",
        UQ,
        [("                self._grid_restore(blocks, stance)\n", "                pass\n")],
        "on a grid point the last off-grid tick's maps are kept (stale) instead of restored",
    ),
    (
        "uq_t_ref_sign",  # (t_g in one helper since 72bf932: build_mpc_problem's and UnifiedQp's)
        D + "planning/lipm_mpc_problem.py",
        [("else t + (tau - dt)", "else t + (dt - tau)")],
        "the shifted reference time t_g = t + tau - dT with the wrong sign",
    ),
    # ---- human_inspired.compiled.plan_tick
    (
        "pt_measured_swapped",
        HC,
        [
            (
                "measured[0], measured[1], measured[2] = h, L[0], L[1]",
                "measured[0], measured[1], measured[2] = h, L[1], L[0]",
            )
        ],
        "the centroidal_momentum port's L_x and L_z swapped",
    ),
    (
        "pt_gravity_params_shifted",
        HC,
        [("params[3:5], A_k, L, bias_l", "params[2:4], A_k, L, bias_l")],
        "the momentum's gravity (m g_x, m g_z) read one parameter early (step_time, m g_x)",
    ),
    # ---- qp.ParametricQp: Clarabel and OSQP on the scaled QP
    (
        "qs_x_not_unscaled",
        QPF,
        [("x = result.get_x_val() * d", "x = result.get_x_val()")],
        "the solution returned in z = x / d, not x",
    ),
    (
        "qs_guess_times_d",
        QPF,
        [("guess = guess / d  #", "guess = guess * d  #")],
        "OSQP's warm start scaled the wrong way (x d instead of x / d)",
    ),
    (
        "qs_ineq_bounds_unscaled",
        QPF,
        [
            (
                "self._ineq.UpdateCoefficients(A_z[:m], lb_z[:m], ub_z[:m])",
                "self._ineq.UpdateCoefficients(A_z[:m], lb, ub)",
            )
        ],
        "the inequality rows scaled but their bounds not (scaling on one side only)",
    ),
    # ---- QpController's one state group, LipmMpcPlanner.references
    (
        "qc_warm_not_stored",
        QC,
        [("            warm[:] = sol.result.x\n", "            warm = sol.result.x\n")],
        "the warm start rebound, not written: the state keeps the first solution forever",
    ),
    (
        "qc_extra_outputs_copied",
        QC,
        [
            (
                "extra = {n: x[block] for n, block in self._extra.items()}",
                "extra = {n: x[block].copy() for n, block in self._extra.items()}",
            )
        ],
        "the task's extra outputs written into copies: the state's blocks stay stale",
    ),
    (
        "qc_memory_not_initialized",
        QC,
        [('        initial[self._blocks["memory"]] = memory0\n', "")],
        "the memory block starts at zeros, not the task's initial memory",
    ),
    (
        "lp_references_swapped",
        LP,
        [
            (
                'port(0), "zmp_reference": split.get_output_port(1)}',
                'port(1), "zmp_reference": split.get_output_port(0)}',
            )
        ],
        "reference_outputs hands out the ZMP reference as the COM reference and back",
    ),
    (
        "lp_filter_reads_accel",
        LP,
        [
            (
                "(x - self._references.Eval(context)[3])",
                "(x - self._references.Eval(context)[2])",
            )
        ],
        "the velocity filter's ZMP read one entry early (the COM acceleration)",
    ),
    # ---- added after the first run (subtler: caches, fallbacks, closures)
    (
        "ca_singular_unsolved",
        CQ,
        [
            (
                "dyn = ContactDynamics.of(kkt.least_squares(), self.nv)  # singular",
                "dyn = ContactDynamics.of(sol, self.nv)  # singular",
            )
        ],
        "a singular KKT system on the fused path takes the unsolved solution array",
    ),
    (
        "gb_first_window_from_t_ref",
        UQ,
        [
            (
                "np.array([t + _WINDOW_EPS]), t_1 + self._dt",
                "np.array([t_ref + _WINDOW_EPS]), t_1 + self._dt",
            )
        ],
        "the first sample's ZMP window from t_g, not from t",
    ),
    (
        "gb_first_cache_by_phase",
        UQ,
        [("key = (self._valid, phase)", "key = phase")],
        "the first sample's cached window kept across the windows' validity (stale)",
    ),
    (
        "qs_scale_flag_ignored",
        QPF,
        [
            (
                "self._equilibrate = _Equilibrator(num_vars, m) if scale else None",
                "self._equilibrate = _Equilibrator(num_vars, m)",
            )
        ],
        "scale=False still solves the scaled QP",
    ),
    (
        "qc_ports_late_binding",
        QC,
        [
            (
                "lambda context, out, block=self._blocks[name]: out.SetFromVector(\n"
                "                    context.get_discrete_state(self._x).value()[block]",
                "lambda context, out: out.SetFromVector(\n"
                "                    context.get_discrete_state(self._x)"
                ".value()[self._blocks[name]]",
            )
        ],
        "the named ports' closures bind `name` late: every port reads the last one's block",
    ),
    (
        "ht_touchdown_without_wrench",
        D + "tasks/human_walking.py",
        [
            (
                "wrench is not None and self.swing_force(wrench, stance)",
                "wrench is None or self.swing_force(wrench, stance)",
            )
        ],
        "the human task declares a touchdown when no foot wrench is measured",
    ),
    (
        "rn_step_count_block_start",
        D + "run.py",
        [
            (
                "self._count_index = built.controller.block(port).start + index",
                "self._count_index = built.controller.block(port).start",
            )
        ],
        "the run monitor reads the step count at its output block's first entry, not its own",
    ),
]

# ---- session 2026-12-25 (second): this session's new code (helper M2) -----------------------
PL = D + "systems/plan_log.py"
BT = D + "bench/tick.py"
ZT = D + "tasks/zmp_tracking.py"
SESSION3_MUTANTS = [
    # ---- plan_log: the references computed after the run from the plan logged at re-plans
    (
        "pl_searchsorted_right",
        PL,
        [('side="left"', 'side="right"')],
        "a logged re-plan time reads the plan made at it (the publish is before the update)",
    ),
    (
        "pl_final_plan_last_logged",
        PL,
        [
            (
                "plans.append(self._plan.Eval(self._plan.get_system().GetMyContextFromRoot(context)))",
                "plans.append(plans[-1])",
            )
        ],
        "the times past the last logged re-plan read the last logged plan, not the final one",
    ),
    (
        "pl_cache_key_times_only",
        PL,
        [
            (
                "key = (times.tobytes(), log.sample_times().tobytes(), "
                "*(p.tobytes() for p in plans))",
                "key = (times.tobytes(),)",
            )
        ],
        "the references' cache keyed by the times alone: a second run's record gets the first's",
    ),
    (
        "pl_zmp_columns_off_by_one",
        PL,
        [('"zmp_reference": slice(3, 6)', '"zmp_reference": slice(2, 5)')],
        "zmp_reference's columns one early (the COM acceleration as the ZMP)",
    ),
    (
        "pl_mutable_log_clock",
        PL,
        [
            (
                "return self._plan_log.sink.FindMutableLog(context)",
                "return self._clock.FindMutableLog(context)",
            )
        ],
        "a reset's Clear empties the state log, not the plan log (a rerun reads stale plans)",
    ),
    (
        "pl_reference_at_plan_time",
        PL,
        [
            (
                "values[i] = self.planner.references_at(t, plan)",
                "values[i] = self.planner.references_at(plan[0], plan)",
            )
        ],
        "each reference evaluated at its plan's start time, not at the record's time",
    ),
    # ---- LipmMpcPlanner.references_at / plan_floats
    (
        "lp_plan_floats_inputs_early",
        LP,
        [("            plan[4 + 3 * n :].tolist(),", "            plan[3 + 3 * n :].tolist(),")],
        "plan_floats' inputs start one entry early (the last sample's ZMP as u_0)",
    ),
    (
        "lp_bounds_at_plan_time",
        LP,
        [
            (
                "lo, hi = self.mpc.schedule.zmp_bounds(t)",
                "lo, hi = self.mpc.schedule.zmp_bounds(t_plan)",
            )
        ],
        "the references' ZMP bounds at the plan's start, not at t",
    ),
    (
        "lp_references_accel_sign",
        LP,
        [
            (
                "return [xc, vc, self._omega**2 * (xc - xz), xz, lo, hi]",
                "return [xc, vc, self._omega**2 * (xz - xc), xz, lo, hi]",
            )
        ],
        "the COM reference's acceleration with the wrong sign (eq. 25)",
    ),
    # ---- diagram.build_diagram: the plan log's stand-ins
    (
        "dg_plan_log_needs_no_state",
        D + "diagram.py",
        [
            (
                "        if name in from_state_log or name in from_plan_log:\n"
                '            if "state" not in logged:',
                "        if name in from_state_log or name in from_plan_log:\n"
                '            if "state" not in logged and name in from_state_log:',
            )
        ],
        "a reference logged without the state is not refused (its stand-in has no clock)",
    ),
    # ---- qp.ParametricQp's MathematicalProgram path
    (
        "qd_direct_with_equalities",
        QPF,
        [
            (
                'self._direct = solver != "daqp" and not scale and not num_eq',
                'self._direct = solver != "daqp" and not scale',
            )
        ],
        "the direct path taken with equalities too: their binding never updated",
    ),
    (
        "qd_direct_with_scale",
        QPF,
        [
            (
                'self._direct = solver != "daqp" and not scale and not num_eq',
                'self._direct = solver != "daqp" and not num_eq',
            )
        ],
        "the direct path taken on a scaled QP: the unscaled data solved, x then multiplied by d",
    ),
    (
        "qd_direct_ineq_skipped",
        QPF,
        [
            (
                "            if m:\n                self._ineq.UpdateCoefficients(A, lb, ub)\n"
                "            return",
                "            return",
            )
        ],
        "the direct path updates the cost only: the inequality rows stay the first tick's",
    ),
    (
        "qs_guess_stored_on_failure",
        QPF,
        [
            (
                "        if ok:\n            self._guess = x\n",
                "        self._guess = x\n",
            )
        ],
        "a failed MathematicalProgram solve's x kept as the next warm start",
    ),
    (
        "qs_status_always_found",
        QPF,
        [
            (
                "_FOUND if found else _status_name(result.get_solution_result()),",
                "_FOUND,",
            )
        ],
        "a failed MathematicalProgram solve reports the status kSolutionFound",
    ),
    (
        "qs_ok_without_finite_check",
        QPF,
        [("        ok = found and all_finite(x)\n", "        ok = found\n")],
        "a MathematicalProgram solution with a NaN counted as good",
    ),
    (
        "qs_osqp_details_swapped",
        QPF,
        [('"osqp": ("status_val", "iter")', '"osqp": ("iter", "status_val")')],
        "OSQP's solver_status and iteration count read from each other's fields",
    ),
    (
        "qs_all_finite_skips_first",
        QPF,
        [("return math.isfinite(sum(x.tolist()))", "return math.isfinite(sum(x.tolist()[1:]))")],
        "all_finite skips the vector's first entry",
    ),
    # ---- bench/tick.py: the A/B studies' helpers
    (
        "bt_patched_restored_in_order",
        BT,
        [
            (
                "for owner, name, value in reversed(saved):",
                "for owner, name, value in saved:",
            )
        ],
        "patched restores in order, not in reverse (equivalent: the saved values are all read "
        "before any is set, so an attribute patched twice gets its original back either way)",
    ),
    (
        "bt_bookkeeping_without_evaluate",
        BT,
        [
            (
                'times["tick"] - sum(times[piece] for piece in PIECES)',
                'times["tick"] - sum(times[piece] for piece in PIECES[1:])',
            )
        ],
        "tick_stats' bookkeeping keeps the evaluate piece",
    ),
    (
        "bt_p10_is_p90",
        BT,
        [("np.percentile(v, 10)", "np.percentile(v, 90)")],
        "tick_stats' p10 is the 90th percentile",
    ),
    (
        "bt_ab_new_old",
        BT,
        [('for v in ("old", "new")', 'for v in ("new", "old")')],
        "ab_markdown's cells new / old under an old / new header",
    ),
    # ---- tick_kernels.walk_plan / stand_plan / finish_tick (the tick's plan and end, compiled)
    (
        "tk_walk_key_late_plus_one",
        TK,
        [
            (
                "return int(out[OUT_STANCE]) + (2 if out[OUT_LATE] > 0.0 else 0)",
                "return int(out[OUT_STANCE]) + (1 if out[OUT_LATE] > 0.0 else 0)",
            )
        ],
        "a late stance's plan key one off (the late left stance takes the on-time right's plan)",
    ),
    (
        "tk_walk_memory_not_kept",
        TK,
        [
            (
                "    memory[MEM_CONFIRMED], memory[MEM_TOUCHDOWN] = out[",
                "    _, _ = out[",
            )
        ],
        "walk_plan does not remember the confirmed step and touchdown time (remember dropped)",
    ),
    (
        "tk_walk_pose_swapped",
        TK,
        [
            (
                "pose = pose_left if leg == 0 else pose_right",
                "pose = pose_right if leg == 0 else pose_left",
            )
        ],
        "the swing sole's pose taken from the stance foot",
    ),
    (
        "tk_walk_jdot_left_always",
        TK,
        [
            (
                "Jdot_v_soles[3 * leg : 3 * leg + 3],",
                "Jdot_v_soles[0:3],",
            )
        ],
        "the swing sole's Jdot v always the left sole's",
    ),
    (
        "tk_walk_rate_dropped",
        TK,
        [
            (
                "x_d, x_rate, x_accel = com_ref[0], com_ref[1], com_ref[2]",
                "x_d, x_rate, x_accel = com_ref[0], 0.0, com_ref[2]",
            )
        ],
        "the COM x target's velocity dropped (the planner's xdot_c)",
    ),
    (
        "tk_walk_touchdown_from_com_z",
        TK,
        [
            (
                "int(memory[MEM_CONFIRMED]), memory[MEM_TOUCHDOWN],",
                "int(memory[MEM_CONFIRMED]), memory[MEM_COM_Z],",
            )
        ],
        "walk_contact reads the touchdown time from the COM z slot (a memory offset)",
    ),
    (
        "tk_stand_z_for_x",
        TK,
        [
            (
                "pitch, v, True, x0, 0.0, 0.0, z0,",
                "pitch, v, True, z0, 0.0, 0.0, x0,",
            )
        ],
        "the stand holds the COM x at z0 and z at x0 (the captured COM's entries swapped)",
    ),
    (
        "tk_finish_warm_on_failure",
        TK,
        [
            (
                "    if ok:\n        x[blocks[U_START] : blocks[U_START] + blocks[NUM_U]] = u\n"
                "        x[blocks[WARM_START]",
                "    x[blocks[WARM_START] : blocks[WARM_START] + blocks[NUM_WARM]] = z\n"
                "    if ok:\n        x[blocks[U_START] : blocks[U_START] + blocks[NUM_U]] = u\n"
                "        x[blocks[WARM_START]",
            )
        ],
        "a failed solve's x written as the warm start (the torques held as they should)",
    ),
    (
        "tk_finish_at_limit_unrelaxed",
        TK,
        [
            (
                "at_limit = ok and delta > relaxed and any_at_limit(u, limits, margin)",
                "at_limit = ok and any_at_limit(u, limits, margin)",
            )
        ],
        "relaxed_at_torque_limit flagged at a torque limit without any relaxation (delta)",
    ),
    (
        "tk_finish_tracking_unfilled",
        TK,
        [
            (
                "    if start >= 0:\n        k = blocks[NUM_TRACKED]",
                "    if start > 0:\n        k = blocks[NUM_TRACKED]",
            )
        ],
        "output_tracking left unfilled when the stack starts at `tracked`'s first entry",
    ),
    # ---- the tasks' plans made once, QpController's bookkeeping
    (
        "zt_supported_caps_swapped",
        ZT,
        [
            (
                "caps[LEFT], caps[RIGHT] = contact._caps.tolist()",
                "caps[RIGHT], caps[LEFT] = contact._caps.tolist()",
            )
        ],
        "double support's Fz caps on the wrong feet (the unloading foot's cap on the other)",
    ),
    (
        "zt_plans_late_order",
        ZT,
        [("        for late in (False, True):", "        for late in (True, False):")],
        "the plans made once in the wrong order: on time flagged late and back",
    ),
    (
        "zt_wrench_always_measured",
        ZT,
        [
            (
                "contact._no_wrench if wrench is None else wrench, wrench is not None,",
                "contact._no_wrench if wrench is None else wrench, True,",
            )
        ],
        "no foot wrench read as a measured zero wrench (a late touchdown never confirmed)",
    ),
    (
        "qc_fill_start_scattered_as_consecutive",
        QC,
        [
            (
                "actual.start if isinstance(actual, slice) else -1,",
                "actual.start if isinstance(actual, slice) else 0,",
            )
        ],
        "a stack whose outputs are not consecutive in `tracked` filled as if they were, from 0",
    ),
    (
        "qc_tick_time_over_solve_time",
        QC,
        [
            (
                'self._tick_time = self._diag.start + DIAG["tick_time"]',
                'self._tick_time = self._diag.start + DIAG["solve_time"]',
            )
        ],
        "the tick's wall time written over the solve time's diagnostics entry",
    ),
    (
        "qc_finish_blocks_nu_for_warm",
        QC,
        [
            (
                "[self.robot.indices.nu, num_vars,",
                "[self.robot.indices.nu, self.robot.indices.nu,",
            )
        ],
        "finish_tick's warm-start block only nu long (the rest of the warm start stale)",
    ),
    # ---- FootWrenchSensor.measure
    (
        "fw_plant_context_never_set",
        D + "systems/foot_wrench_sensor.py",
        [
            (
                "kinematics = False  # the sensor's plant context set to the state",
                "kinematics = True  # the sensor's plant context set to the state",
            ),
            (
                "kinematics = False  # the sensor's plant context set to robot_state",
                "kinematics = True  # the sensor's plant context set to robot_state",
            ),
        ],
        "the sole points from the sensor's plant context as it was (never set to the state)",
    ),
]
