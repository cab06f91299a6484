"""The LIPM-MPC: problem matrices, bounds, infeasibility, the closed-loop walk, ZmpPlanner check."""

import numpy as np
import pytest

from drake_biped.bench.lipm import bench_lipm_mpc
from drake_biped.control.qp import QP_SOLVERS
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm import lipm_state_at
from drake_biped.planning.lipm_mpc import (
    InfeasiblePlanError,
    LipmMpc,
    MpcConfig,
    interpolate_plan,
    simulate_closed_loop,
)
from drake_biped.planning.zmp_planner_check import compare_with_zmp_planner

Z0 = 0.8  # COM height [m]
L = 0.10  # step length [m]


@pytest.fixture(scope="module")
def schedule() -> GaitSchedule:
    return GaitSchedule(GaitConfig())


@pytest.fixture(scope="module")
def walks(schedule) -> dict:
    """The 10-step closed-loop walks, by (terminal constraints, solver)."""
    out = {}
    for terminal, solver in [(False, "clarabel"), (True, "clarabel"), (False, "osqp")]:
        cfg = MpcConfig(com_height=Z0, terminal_constraints=terminal, solver=solver)
        out[terminal, solver] = simulate_closed_loop(LipmMpc(cfg, schedule), np.zeros(3))
    return out


@pytest.mark.parametrize(
    "field, value",
    [("com_height", 0.0), ("dt", 0.0), ("horizon_steps", 1), ("w1", 0.0), ("w2", -1.0)]
    + [("discretization", "rk4"), ("solver", "gurobi"), ("bound_tolerance", 0.0)],
)
def test_config_rejects_bad_values(field, value):
    kwargs = {"com_height": Z0, field: value}
    with pytest.raises(ValueError, match=f"MpcConfig.{field}"):
        MpcConfig(**kwargs)


def test_problem_matrices(schedule):
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    x0 = np.array([0.01, 0.02, 0.0])
    prob = mpc.problem(1.5, x0)
    n = 30
    assert prob.H.shape == (n, n) and prob.A_ineq.shape == (n, n) and prob.A_eq.shape == (1, n)
    np.testing.assert_allclose(prob.H, prob.H.T)
    assert np.all(np.linalg.eigvalsh(prob.H) > 0)
    np.testing.assert_allclose(prob.times, 1.5 + 0.1 * np.arange(n + 1))
    # The prediction rows against the LIPM itself.
    U = np.linspace(-0.1, 0.1, n)
    X = prob.predict(U)
    x = x0.copy()
    for k in range(n):
        x = lipm_state_at(x, U[k], 0.1, mpc.config.omega)
        np.testing.assert_allclose(X[k + 1], x, rtol=1e-9, atol=1e-12)
    # Eq. 28's rows are the predicted ZMP: lb <= A_ineq U <= ub is zmp_lo <= X_z <= zmp_hi.
    np.testing.assert_allclose(prob.A_ineq @ U - prob.ub, X[1:, 2] - prob.zmp_hi, atol=1e-12)
    np.testing.assert_allclose(prob.A_ineq @ U - prob.lb, X[1:, 2] - prob.zmp_lo, atol=1e-12)
    # The cost is eq. 36 plus the COM-goal term, in the 1/2 U'HU + f'U convention.
    cfg = mpc.config
    zeta_n = X[-1, 0] - X[-1, 1] / cfg.omega
    j = cfg.w1 * U @ U + cfg.w2 * np.sum((X[1:, 2] - prob.zmp_goal) ** 2)
    j += cfg.w_goal * (zeta_n - prob.com_goal) ** 2
    j0 = cfg.w2 * np.sum((prob.zmp_offset - prob.zmp_goal) ** 2)
    j0 += cfg.w_goal * (mpc.structure.zeta_x0 @ x0 - prob.com_goal) ** 2
    assert 0.5 * U @ prob.H @ U + prob.f @ U + j0 == pytest.approx(j, rel=1e-10)


def test_three_domains_follow_the_phase(schedule):
    """In single support at phase time 0.5 s: N1 = 15, N2 = 10, N3 = 5 (AMBER3.md, Sec. III-D).

    A sample on a phase change is constrained by both phases (the ZMP is linear between samples),
    so the touchdown sample at k = 15 takes the single-support bounds and the lift-off sample at
    k = 25 the next stance's: the counts come out 15, 9, 6. In double support at phase time 0.3 s
    (N1 = 7, N2 = 20, N3 = 3), likewise 6, 21, 3.
    """
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    prob = mpc.problem(1.5, np.zeros(3))
    lo, hi = prob.zmp_lo, prob.zmp_hi
    ss1 = np.isclose(lo, -0.05) & np.isclose(hi, 0.15)
    ds = np.isclose(lo, -0.05) & np.isclose(hi, L + 0.15)
    ss2 = np.isclose(lo, L - 0.05) & np.isclose(hi, L + 0.15)
    assert [int(np.sum(m)) for m in (ss1, ds, ss2)] == [15, 9, 6]
    assert np.all(ss1[:15]) and np.all(ds[15:24]) and np.all(ss2[24:])
    # In double support at phase time 0.3 s: the rest of this DS, a whole SS, the next DS.
    prob = mpc.problem(3.3, np.array([0.05, 0.03, 0.05]))
    n_ds = np.isclose(prob.zmp_lo, -0.05) & np.isclose(prob.zmp_hi, L + 0.15)
    n_ss = np.isclose(prob.zmp_lo, L - 0.05) & np.isclose(prob.zmp_hi, L + 0.15)
    n_ds2 = np.isclose(prob.zmp_lo, -0.05 + L) & np.isclose(prob.zmp_hi, 2 * L + 0.15)
    assert [int(np.sum(m)) for m in (n_ds, n_ss, n_ds2)] == [6, 21, 3]


@pytest.mark.parametrize("solver", ["clarabel", "osqp"])
@pytest.mark.parametrize("terminal", [False, True])
def test_plans_respect_the_bounds(schedule, solver, terminal):
    cfg = MpcConfig(com_height=Z0, solver=solver, terminal_constraints=terminal)
    mpc = LipmMpc(cfg, schedule)
    for t0, x0 in [(0.0, [0.0, 0.0, 0.0]), (2.0, [0.06, 0.03, 0.06]), (3.5, [0.1, 0.04, 0.1])]:
        plan = mpc.plan(t0, np.array(x0))
        assert np.all(np.isfinite(plan.X)) and np.all(np.isfinite(plan.U))
        assert np.all(plan.X[1:, 2] >= plan.zmp_lo - 1e-6)
        assert np.all(plan.X[1:, 2] <= plan.zmp_hi + 1e-6)
        assert plan.bound_violation <= cfg.bound_tolerance
        assert abs(plan.dcm_residual) < 1e-6 or terminal
        if terminal:
            assert abs(plan.X[-1, 0] - plan.com_goal) < 1e-6 and abs(plan.X[-1, 1]) < 1e-6


def test_off_grid_plans_keep_the_continuous_zmp_in_the_support(schedule):
    """Re-planning every control tick puts phase changes between samples: still inside.

    63 ms before the touchdown at t = 3 s, the COM above the landing foot's ankle (0.1 m) at
    0.3 m/s: its capture point is beyond the stance toe (0.15 m), so the ZMP presses the toe
    until the touchdown and then moves onto the new foot. A sample constrained only by the support
    at its own time (double support at 3.037 s) would let the ZMP leave the toe before 3 s.
    """
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    for t0, x0 in [(2.937, [L, 0.3, 0.15]), (3.951, [0.15, 0.05, 0.15]), (5.0005, [L, 0.0, L])]:
        plan = mpc.plan(t0, np.array(x0))
        t = np.linspace(t0, plan.times[-1], 6001)
        zmp = np.array([plan.state_at(ti)[2] for ti in t])
        lo, hi = schedule.zmp_bounds(t)
        assert np.all(zmp >= lo - 1e-6) and np.all(zmp <= hi + 1e-6)


def test_solvers_agree(schedule):
    x0 = np.array([0.06, 0.03, 0.06])
    plans = [
        LipmMpc(MpcConfig(com_height=Z0, solver=s), schedule).plan(2.0, x0)
        for s in ("clarabel", "osqp")
    ]
    np.testing.assert_allclose(plans[0].X, plans[1].X, atol=1e-5)


def test_interpolation_is_the_continuous_lipm(schedule):
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    plan = mpc.plan(2.0, np.array([0.06, 0.03, 0.06]))
    for k in (0, 7, 29):
        np.testing.assert_allclose(plan.state_at(plan.times[k]), plan.X[k], atol=1e-12)
    t = plan.times[7] + 0.037
    expected = lipm_state_at(plan.X[7], plan.U[7], 0.037, mpc.config.omega)
    np.testing.assert_allclose(plan.state_at(t), expected, atol=1e-14)
    np.testing.assert_allclose(plan.state_at(plan.times[-1] + 5.0), plan.X[-1])
    np.testing.assert_allclose(interpolate_plan(plan.X, plan.U, -1.0, 0.1, 3.5), plan.X[0])


def test_a_step_too_long_for_the_time_given_is_infeasible():
    """A 1 m step after 0.1 s of double support and 0.3 s of single support on a 20 cm foot."""
    schedule = GaitSchedule(GaitConfig(step_length=1.0, t_ss=0.3, t_ds=0.1, initial_ds=0.1))
    for terminal in (False, True):
        mpc = LipmMpc(MpcConfig(com_height=Z0, terminal_constraints=terminal), schedule)
        with pytest.raises(InfeasiblePlanError, match=r"t0 = 0\.000 s") as info:
            simulate_closed_loop(mpc, np.zeros(3))
        assert isinstance(info.value, RuntimeError) and info.value.t0 == 0.0
        assert "Infeasible" in info.value.reason


def test_an_uncapturable_state_is_infeasible_with_its_time(schedule):
    mpc = LipmMpc(MpcConfig(com_height=Z0, solver="osqp"), schedule)
    # In single support on the right foot (at 0.1 m), the COM above it but at 1 m/s: its
    # capture point is 29 cm ahead, beyond the toe, and the next step comes in 1.5 s.
    with pytest.raises(InfeasiblePlanError, match=r"t0 = 4\.500 s"):
        mpc.plan(4.5, np.array([L, 1.0, L]))
    lo, hi = mpc.capture_region(4.5)
    assert hi < L + 1.0 / mpc.config.omega
    assert lo <= L <= hi  # at rest above the foot it is capturable
    mpc.plan(4.5, np.array([L, 0.0, L]))


def _walk_checks(result, schedule):
    m = result.metrics(schedule)
    assert m["zmp_bound_violation_m"] <= 1e-3  # never leaves its bounds by more than 1 mm
    assert m["min_zmp_margin_m"] > -1e-6
    # One step length per step: each to 5 mm (the first ones accelerate), on average to 1 mm.
    np.testing.assert_allclose(m["com_advance_per_step_m"], L, atol=5e-3)
    assert m["mean_com_advance_m"] == pytest.approx(L, abs=1e-3)
    assert abs(m["final_com_error_m"]) < 0.01  # ends within 1 cm of the final midpoint
    assert abs(m["final_com_velocity_mps"]) < 0.01
    assert np.all(np.isfinite(result.states))
    return m


def test_closed_loop_walk(walks, schedule):
    m = _walk_checks(walks[False, "clarabel"], schedule)
    assert m["terminal_residual_max"] is None
    assert m["capture_residual_max_m"] < 1e-9


def test_closed_loop_walk_with_terminal_constraints(walks, schedule):
    m = _walk_checks(walks[True, "clarabel"], schedule)
    assert m["terminal_residual_max"] < 1e-6  # the terminal constraint holds to 1e-6


def test_closed_loop_walk_osqp_matches_clarabel(walks, schedule):
    _walk_checks(walks[False, "osqp"], schedule)
    np.testing.assert_allclose(
        walks[False, "osqp"].states, walks[False, "clarabel"].states, atol=1e-5
    )


def test_closed_loop_walk_euler(schedule):
    cfg = MpcConfig(com_height=Z0, discretization="euler", solver="osqp")
    _walk_checks(simulate_closed_loop(LipmMpc(cfg, schedule), np.zeros(3)), schedule)


def test_cross_check_with_drakes_zmp_planner(walks, schedule):
    """Drake's ZmpPlanner (R = 1e-4, infinite horizon, no ZMP constraints) on the same walk.

    With tracking weights (w1 = 1e-4, w2 = 1) both planners follow the same reference, so their
    COMs must agree. Tolerances: 3 mm overall, set by the first ~0.5 s where each leaves rest in
    its own way (Drake's ZMP is an output and jumps 2.3 cm at t = 0, ours is a state and moves
    continuously; measured 1.7 mm); 1 mm after 2 s, where the difference is bounded by the ZMP
    difference, itself bounded by the error of our piecewise-linear ZMP against the smooth
    reference, dT^2 / 8 max |z''| = 0.75 mm (measured 0.12 mm in COM).

    With eq. (36)'s default weights our ZMP lags the reference by cm (time constant sqrt(w1 / w2)
    ~ 3 s) while staying in its bounds, so the COMs differ by cm; the LIPM's bounded COM is the ZMP
    smoothed by a kernel of unit area, so the COM difference stays below the ZMP difference.
    """
    tracking = MpcConfig(com_height=Z0, w1=1e-4, w2=1.0)
    result = simulate_closed_loop(LipmMpc(tracking, schedule), np.zeros(3))
    check = compare_with_zmp_planner(result, schedule, Z0)
    assert check.max_com_difference < 3e-3
    late = check.times > 2.0
    assert np.max(np.abs(check.com_mpc - check.com_drake)[late]) < 1e-3
    assert check.drake_zmp_bound_violation == 0.0

    check = compare_with_zmp_planner(walks[False, "clarabel"], schedule, Z0)
    assert check.max_com_difference <= check.max_zmp_difference + 1e-3
    assert 0.01 < check.max_com_difference < 0.1  # they must differ: cm, not mm, not m


def test_bench_returns_rows_without_timing_assertions():
    rows = bench_lipm_mpc(horizons=(10,), repeats=1, num_steps=1)
    assert {(r["solver"], r["horizon_steps"]) for r in rows} == {(s, 10) for s in QP_SOLVERS}
    for row in rows:
        assert row["num_solves"] > 0
        assert np.isfinite([row["solve_median_ms"], row["solve_p99_ms"], row["wall_p99_ms"]]).all()


def test_source_cost_is_com_replans(schedule):
    """cost "source": w1 U'U + w2 |X_c - x_c^goal|^2 + w3 |Xdot_c|^2 (+ the soft goal), the
    authors' COM_replan.m, against the cost evaluated on predicted trajectories."""
    cfg = MpcConfig(com_height=Z0, cost="source", w2=0.3, w3=0.2)
    mpc = LipmMpc(cfg, schedule)
    x0 = np.array([0.02, 0.05, 0.01])
    prob = mpc.problem(2.3, x0)

    def cost(U):
        X = prob.predict(U)
        zeta = X[-1, 0] - X[-1, 1] / cfg.omega
        return (
            cfg.w1 * U @ U
            + 0.3 * np.sum((X[1:, 0] - prob.com_goal) ** 2)
            + 0.2 * np.sum(X[1:, 1] ** 2)
            + cfg.w_goal * (zeta - prob.com_goal) ** 2
        )

    rng = np.random.default_rng(1)
    U0 = np.zeros(cfg.horizon_steps)
    for _ in range(3):
        U = 0.1 * rng.normal(size=cfg.horizon_steps)
        quadratic = 0.5 * U @ prob.H @ U + prob.f @ U
        assert quadratic == pytest.approx(cost(U) - cost(U0), rel=1e-9, abs=1e-12)
    with pytest.raises(ValueError, match="MpcConfig.cost"):
        MpcConfig(com_height=Z0, cost="zmp")


def test_closed_loop_walk_with_the_source_cost(schedule):
    """The source's COM cost walks the LIPM too (ZMP inside its bounds, one step per step)."""
    cfg = MpcConfig(com_height=Z0, cost="source")
    _walk_checks(simulate_closed_loop(LipmMpc(cfg, schedule), np.zeros(3)), schedule)


def test_capture_region_is_continuous_across_phase_changes():
    """The backward recursion through phases of unequal length (1.2 s first DS, 2 s SS, 0.5 s
    DS): the region just before a phase change equals the region just after it."""
    sched = GaitSchedule(GaitConfig(num_steps=3, t_ss=2.0, t_ds=0.5, initial_ds=1.2))
    region = LipmMpc(MpcConfig(com_height=Z0), sched).capture_region
    for phase in sched.phases[1:]:
        before, after = region(phase.t_start - 1e-9), region(phase.t_start)
        np.testing.assert_allclose(before, after, atol=1e-6)


def _fake_solution(mpc, U):
    """Makes the MPC's QP return U as an optimal solution (to exercise the post-solve checks)."""
    qp = mpc._qp()
    real = qp.solve

    def solve(initial_guess=None):
        result = real(initial_guess)
        result.x = np.asarray(U, dtype=float)
        result.ok = True
        return result

    qp.solve = solve


def test_a_solution_outside_the_zmp_bounds_is_never_returned(schedule):
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    _fake_solution(mpc, np.full(mpc.config.horizon_steps, 1.0))  # the ZMP runs off at 1 m/s
    with pytest.raises(InfeasiblePlanError, match="leaves"):
        mpc.plan(0.5, np.zeros(3))


def test_a_solution_whose_com_cannot_be_caught_is_never_returned():
    """At the end of a one-step walk, the COM 1 cm ahead of the ZMP and moving at 0.2 m/s: a
    constant ZMP (U = 0) stays inside the final support but the COM runs away."""
    sched = GaitSchedule(GaitConfig(num_steps=1))
    mpc = LipmMpc(MpcConfig(com_height=Z0), sched)
    x_mid = sched.final_midpoint
    _fake_solution(mpc, np.zeros(mpc.config.horizon_steps))
    with pytest.raises(InfeasiblePlanError, match="cannot be caught"):
        mpc.plan(sched.end_time - 0.5, np.array([x_mid + 0.01, 0.2, x_mid]))


def test_a_solution_missing_the_terminal_goal_is_never_returned():
    sched = GaitSchedule(GaitConfig(num_steps=1))
    mpc = LipmMpc(MpcConfig(com_height=Z0, terminal_constraints=True), sched)
    _fake_solution(mpc, np.zeros(mpc.config.horizon_steps))
    x_mid = sched.final_midpoint
    with pytest.raises(InfeasiblePlanError, match="terminal COM misses"):
        mpc.plan(sched.end_time - 0.5, np.array([x_mid + 1e-3, 0.0, x_mid]))


def test_interpolation_starts_from_the_previous_sample(schedule):
    """Past the middle of a sample (0.63 of it) the state still follows from sample k."""
    mpc = LipmMpc(MpcConfig(com_height=Z0), schedule)
    plan = mpc.plan(2.0, np.array([0.06, 0.03, 0.06]))
    t = plan.times[4] + 0.063
    expected = lipm_state_at(plan.X[4], plan.U[4], 0.063, mpc.config.omega)
    np.testing.assert_allclose(plan.state_at(t), expected, atol=1e-14)
