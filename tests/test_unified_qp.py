"""The unified QP of eq. 37 alone: synthesis equality, ZMP bounds, blocks, coordinates."""

import dataclasses

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.unified_qp import SYNTHESIS_ZMP, UnifiedQp
from drake_biped.planning.lipm_mpc import LipmMpc

H = 0.001  # control period [s]
T_DS = 0.5  # mid initial double support [s]
T_SS = 2.0  # mid-swing of the right foot (left stance) [s]
# Accepted residual of the synthesis equality [m/s^2]: Clarabel is exact, OSQP stops at 1e-6 in
# the chapter's units (m), i.e. ~1e-5 m/s^2 after multiplying by omega^2 ~ 15 1/s^2.
SYNTHESIS_TOL = {"clarabel": 1e-8, "osqp": 1e-4}


def _outputs(robot, snap, stance):
    builder = OutputBuilder(robot, snap).com_z((snap.com[1], 0.0, 0.0))
    builder.torso_pitch((0.0, 0.0, 0.0))
    if stance != BOTH:
        swing = "right" if stance == ("left",) else "left"
        p = snap.soles[swing].pose
        builder.sole(swing, p, np.zeros(3), np.zeros(3))  # hold the swing sole where it is
    return builder.build()


def _case(robot, setup, stance, **kwargs):
    snap, schedule, mpc, clf = setup
    solver = kwargs.pop("solver", "clarabel")
    mpc = dataclasses.replace(mpc, **kwargs.pop("mpc", {}))
    qp = UnifiedQp(dataclasses.replace(clf, solver=solver), robot.B, mpc, schedule, H, **kwargs)
    return qp, snap, _outputs(robot, snap, stance)


# Every reading with Clarabel (the default solver); OSQP with the default reading. Cold-started
# OSQP needs ~1000 iterations here and hits its 4000-iteration limit for "first_sample" in single
# support (README, "Unified QP vs separate MPC + CLF-QP").
SOLVER_CASES = [("clarabel", s) for s in SYNTHESIS_ZMP] + [("osqp", "next_tick")]


@pytest.mark.parametrize("solver, synthesis", SOLVER_CASES)
@pytest.mark.parametrize("stance, t", [(BOTH, T_DS), (("left",), T_SS)], ids=["ds", "ss"])
def test_full_model_com_acceleration_equals_the_lipms(robot, at_rest, solver, synthesis, stance, t):
    qp, snap, outputs = _case(robot, at_rest, stance, solver=solver, synthesis_zmp=synthesis)
    # The LIPM's ZMP 2 cm behind the COM: the COM must accelerate forward, omega^2 * 0.02.
    zmp_state = float(snap.com[0]) - 0.02
    sol = qp.solve(snap, ClfProblem(stance, outputs), t, zmp_state)
    assert sol.ok, sol.result.status
    assert sol.com_accel == pytest.approx(sol.lipm_accel, abs=SYNTHESIS_TOL[solver])
    if synthesis == "source":  # the source's MPC starts from x_z0 = x_c
        zmp_state = float(snap.com[0])
        assert sol.mpc.x0[2] == zmp_state
    # x_z = x_z0 + tau U_0 with the lead of the chosen reading; the state advances by h U_0.
    lead = {"next_tick": H, "current": 0.0, "first_sample": qp.mpc_config.dt, "source": 1.0}
    lead = lead[synthesis]
    assert sol.zmp == pytest.approx(zmp_state + lead * sol.U[0], abs=1e-12)
    assert sol.next_zmp_state == pytest.approx(zmp_state + H * sol.U[0], abs=1e-12)
    omega2 = qp.mpc_config.omega**2
    assert sol.lipm_accel == pytest.approx(omega2 * (snap.com[0] - sol.zmp), abs=1e-12)
    if synthesis != "source":  # (source: x_z0 = x_c, the acceleration is -omega^2 (1 s) U_0)
        assert sol.lipm_accel > 0.0  # forward
    if synthesis == "current":  # x_z = x_z0 exactly: omega^2 * 0.02 m
        assert sol.lipm_accel == pytest.approx(omega2 * 0.02, rel=1e-9)
    # The CLF part keeps its own limits.
    cfg = qp.clf_config
    assert np.all(np.abs(sol.u) <= cfg.torque_limit + 1e-5)
    for _fx, fz, my in sol.clf.wrenches.values():
        assert fz >= cfg.min_normal_force - 1e-4
        back, front = qp.clf.zmp_bounds
        assert back - 1e-5 <= -my / fz <= front + 1e-5


@pytest.mark.parametrize("solver", ["clarabel", "osqp"])
@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
def test_mpc_part_keeps_the_zmp_bounds_and_binds_them_when_pushed(robot, at_rest, solver, terminal):
    qp, snap, outputs = _case(
        robot, at_rest, BOTH, solver=solver, mpc={"terminal_constraints": terminal}
    )
    # The COM moving forward at 0.4 m/s: the plan must put the ZMP at the front edge.
    state = np.concatenate([snap.q, snap.v])
    v = state[len(snap.q) :]
    v[0] = 0.4  # base x velocity [m/s] of the planar joint
    moving = robot.evaluate(state)
    sol = qp.solve(
        moving, ClfProblem(BOTH, _outputs(robot, moving, BOTH)), T_DS, float(moving.com[0])
    )
    assert sol.ok, sol.result.status
    plan = sol.mpc.predict(sol.U)
    tol = qp.mpc_config.bound_tolerance
    assert np.all(plan[1:, 2] >= sol.mpc.zmp_lo - tol)
    assert np.all(plan[1:, 2] <= sol.mpc.zmp_hi + tol)
    assert np.max(plan[1:, 2] - sol.mpc.zmp_hi) > -1e-4, "the front bound must bind"
    if terminal:
        assert plan[-1, 0] == pytest.approx(sol.mpc.com_goal, abs=1e-5)
        assert plan[-1, 1] == pytest.approx(0.0, abs=1e-5)
    else:
        assert sol.mpc.dcm_residual(sol.U) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
def test_without_coupling_the_mpc_part_is_the_separate_mpc(robot, at_rest, terminal):
    """With x_z = x_z0 the blocks decouple: U is the LIPM-MPC's own plan from the same state."""
    qp, snap, outputs = _case(
        robot, at_rest, BOTH, synthesis_zmp="current", mpc={"terminal_constraints": terminal}
    )
    zmp_state = float(snap.com[0]) + 0.01
    sol = qp.solve(snap, ClfProblem(BOTH, outputs), T_DS, zmp_state)
    plan = LipmMpc(qp.mpc_config, qp.schedule).plan(T_DS, sol.mpc.x0)
    np.testing.assert_allclose(sol.U, plan.U, atol=1e-6)


def test_solver_coordinates_leave_cost_and_rows_unchanged(robot, at_rest):
    """[u; y; delta; g] (y = B_z U, g the lifted goal term) against eq. 37 in [u; U; delta]."""
    qp, snap, outputs = _case(robot, at_rest, ("left",))
    zmp_state = float(snap.com[0])
    blocks = qp.assemble(snap, ClfProblem(("left",), outputs), T_SS, zmp_state)
    clf, mpc = blocks.clf, blocks.mpc
    assert qp.lifted and qp.num_vars == qp.nu + qp.N + 2
    rng = np.random.default_rng(0)
    nu = qp.nu
    for _ in range(3):
        u, U, delta = rng.normal(size=nu), 0.1 * rng.normal(size=qp.N), abs(rng.normal())
        z = np.concatenate([u, mpc.zmp_rows @ U, [delta], [qp.structure.zeta_row @ U]])
        z_clf = np.concatenate([u, [delta]])
        cost = 0.5 * z @ blocks.H @ z + blocks.f @ z
        expected = (0.5 * z_clf @ clf.H @ z_clf + clf.f @ z_clf) + (0.5 * U @ mpc.H @ U + mpc.f @ U)
        assert cost == pytest.approx(expected, rel=1e-9)
        m = len(clf.lb)
        np.testing.assert_allclose(blocks.A[:m] @ z, clf.A @ z_clf, atol=1e-9)
        np.testing.assert_allclose(blocks.A[m:] @ z, mpc.A_ineq @ U, atol=1e-12)
        n_eq = len(mpc.b_eq)
        np.testing.assert_allclose(blocks.A_eq[:n_eq] @ z, mpc.A_eq @ U, atol=1e-9)
        assert blocks.A_eq[n_eq] @ z == pytest.approx(0.0, abs=1e-12)  # g = zeta_row U
    np.testing.assert_array_equal(blocks.lb[m:], mpc.lb)
    np.testing.assert_array_equal(blocks.ub[m:], mpc.ub)


def test_zero_goal_weight_needs_no_lifting(robot, at_rest):
    qp, snap, outputs = _case(robot, at_rest, BOTH, mpc={"w_goal": 0.0})
    assert not qp.lifted and qp.num_vars == qp.nu + qp.N + 1
    sol = qp.solve(snap, ClfProblem(BOTH, outputs), T_DS, float(snap.com[0]))
    assert sol.ok
    assert sol.com_accel == pytest.approx(sol.lipm_accel, abs=1e-8)


def test_infeasible_tick_is_reported_not_raised(robot, at_rest):
    snap, schedule, mpc, clf = at_rest
    heavy = dataclasses.replace(clf, min_normal_force=1000.0)  # 30 N m cannot push 2000 N
    qp = UnifiedQp(heavy, robot.B, mpc, schedule, H)
    sol = qp.solve(snap, ClfProblem(BOTH, _outputs(robot, snap, BOTH)), T_DS, float(snap.com[0]))
    assert not sol.ok


def test_bad_arguments(robot, at_rest):
    snap, schedule, mpc, clf = at_rest
    with pytest.raises(ValueError, match="synthesis_zmp must be one of"):
        UnifiedQp(clf, robot.B, mpc, schedule, H, synthesis_zmp="lagged")
    with pytest.raises(ValueError, match="control_period must be positive"):
        UnifiedQp(clf, robot.B, mpc, schedule, 0.0)
    qp = UnifiedQp(clf, robot.B, mpc, schedule, H)
    with pytest.raises(ValueError, match="unknown contact mode"):
        qp.assemble(snap, ClfProblem(("hands",), _outputs(robot, snap, BOTH)), T_DS, 0.0)
        qp.assemble(snap, ("hands",), _outputs(robot, snap, BOTH), T_DS, 0.0)


@pytest.mark.parametrize("stance, t", [(BOTH, T_DS), (("left",), T_SS)], ids=["ds", "ss"])
def test_synthesis_holds_for_a_moving_robot(robot, at_rest, stance, t):
    """With the joints moving the COM has a bias acceleration Jdot v: the synthesis equality
    must still equate the full model's COM acceleration with the LIPM's."""
    qp, snap, _ = _case(robot, at_rest, stance)
    rng = np.random.default_rng(5)
    state = np.concatenate([snap.q, snap.v])
    state[len(snap.q) + 3 :] = 0.8 * rng.normal(size=robot.nv - 3)  # joint velocities
    moving = robot.evaluate(state)
    assert abs(moving.com_Jdot_v[0]) > 1e-2  # a bias worth checking
    zmp_state = float(moving.com[0]) - 0.01
    sol = qp.solve(moving, ClfProblem(stance, _outputs(robot, moving, stance)), t, zmp_state)
    assert sol.ok, sol.result.status
    assert sol.com_accel == pytest.approx(sol.lipm_accel, abs=1e-7)


def test_a_solution_whose_plan_leaves_the_zmp_bounds_is_not_ok(robot, at_rest):
    """The post-solve check: a 'solved' result whose predicted ZMP leaves eq. 28's bounds (here
    forced: y = 1 m on every sample) is reported as failed, so the controller holds."""
    qp, snap, outputs = _case(robot, at_rest, BOTH)
    solver = qp._qps[BOTH]
    real = solver.solve

    def solve(initial_guess=None):
        result = real(initial_guess)
        result.x = result.x.copy()
        result.x[qp.layout["y"]] = 1.0
        return result

    solver.solve = solve
    sol = qp.solve(snap, ClfProblem(BOTH, outputs), T_DS, float(snap.com[0]))
    assert sol.result.ok and not sol.ok


def test_a_further_clf_term_is_embedded_by_name(robot, at_rest):
    """The unified QP takes the CLF-QP's columns by name: a second CLF term's slack (eq. 59's
    delta_k) gets its own column between the MPC block and the lifted goal, and the solution
    holds its row."""
    from test_qp_layout import _TorsoRateClf

    snap, schedule, mpc, clf = at_rest
    term = _TorsoRateClf(robot)
    qp = UnifiedQp(clf, robot.B, mpc, schedule, H, terms=(term,))
    assert qp.layout.names == ("u", "y", "delta", "delta_k", "g")
    np.testing.assert_array_equal(
        qp.clf.layout.indices_in(qp.layout), [0, 1, 2, 3, 4, 5, qp.nu + qp.N, qp.nu + qp.N + 1]
    )
    problem = ClfProblem(BOTH, _outputs(robot, snap, BOTH), targets={"delta_k": 1.0})
    sol = qp.solve(snap, problem, T_DS, float(snap.com[0]))
    assert sol.ok, sol.result.status
    w_ddot = float(term.J @ sol.clf.v_dot)
    assert -2 * w_ddot <= -10 + sol.clf.slacks["delta_k"] + 1e-6  # its row, with its slack
    assert sol.com_accel == pytest.approx(sol.lipm_accel, abs=1e-8)  # the synthesis still holds
