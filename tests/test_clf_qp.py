"""The RES-CLF-QP of clf_qp.py alone, on snapshots of a standing and a moving robot: what each
row enforces, the exact penalty, the relaxation's units."""

import dataclasses

import numpy as np
import pytest

from drake_biped.control.clf import ResClf
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig, contact_constrained_dynamics
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder

EPS = 50.0


def _qp(robot, **kwargs):
    cfg = ClfQpConfig(**kwargs)
    limits = robot.torque_limits(cfg.torque_limit)
    return ClfQp(cfg, robot.B, {BOTH: 3, ("left",): 6}, torque_limits=limits)


def _outputs(robot, snap, com_z_error=(0.0, 0.0)):
    """COM x, COM z and torso held where they are, COM z with the error (y, y_dot) given."""
    e, e_dot = com_z_error
    builder = OutputBuilder(robot, snap).com_x((snap.com[0], 0.0, 0.0))
    builder.com_z((snap.com[1] - e, -e_dot, 0.0))  # y - y_d = e, y_dot - y_d_dot = e_dot at v = 0
    return builder.torso_pitch((snap.torso_pitch, 0.0, 0.0)).build()


def _v_dot_of_v(clf, outputs, sol, snap):
    """(V, V_dot) of the solution: V_dot = L_f V + L_g V mu with mu the planned output error
    acceleration."""
    V, LfV, LgV = clf.evaluate(outputs.eta)
    mu = outputs.J @ sol.v_dot + outputs.bias
    return V, LfV + LgV @ mu


def test_the_clf_holds_exactly_where_the_old_penalty_relaxed_it(robot, stance_state):
    """A COM-z error along P_eps's top eigenvector (a growing error, y_dot = epsilon y) while
    standing, no torque near its limit: the CLF row can hold, so the exact penalty must keep
    delta = 0 and V_dot = -rate V. The former p_1 = 1e5 (0.92 of the row's multiplier, with
    p = 10 on the normalized delta) relaxed it here (V_dot / V = -13.1 instead of -18.3)."""
    snap = robot.evaluate(stance_state)
    outputs = _outputs(robot, snap, com_z_error=(2e-4, EPS * 2e-4))
    clf = ResClf(3, EPS)
    c = clf.normalization
    old = _qp(robot, exact_penalty=1e5 / (clf.max_multiplier / c), relaxation_weight=10 * c**2)
    sol_old = old.solve(snap, ClfProblem(BOTH, outputs))
    V, V_dot = _v_dot_of_v(clf, outputs, sol_old, snap)
    assert sol_old.result.ok
    assert sol_old.delta > 1e-3 * V  # relaxed ...
    assert V_dot / V > -0.8 * clf.rate  # ... and the decay well short of the rate
    assert np.max(np.abs(sol_old.u)) < 0.5 * old.torque_limits.max()  # not for lack of torque

    new = _qp(robot)
    sol = new.solve(snap, ClfProblem(BOTH, outputs))
    V, V_dot = _v_dot_of_v(clf, outputs, sol, snap)
    assert sol.result.ok
    assert sol.delta * c <= 1e-9  # zero to solver precision (its units)
    assert V_dot / V == pytest.approx(-clf.rate, rel=1e-4)
    assert np.max(np.abs(sol.u)) < 0.5 * new.torque_limits.max()


def test_without_the_exact_penalty_the_relaxation_is_cheap(robot, stance_state):
    """p delta^2 alone (the source's p = 10, its units) relaxes the row at the same state."""
    snap = robot.evaluate(stance_state)
    outputs = _outputs(robot, snap, com_z_error=(2e-4, EPS * 2e-4))
    sol = _qp(robot, exact_penalty=0.0).solve(snap, ClfProblem(BOTH, outputs))
    V, V_dot = _v_dot_of_v(ResClf(3, EPS), outputs, sol, snap)
    assert sol.delta > 1e-3 * V
    assert V_dot == pytest.approx(-ResClf(3, EPS).rate * V + sol.delta, rel=1e-4)  # row binds


@pytest.mark.parametrize("rate", ["theory", "eq33", "source"])
def test_the_rate_convention_sets_the_required_decay(robot, stance_state, rate):
    """V_dot = -rate V on a binding row, with rate c3 epsilon, epsilon or epsilon / lambda_max."""
    snap = robot.evaluate(stance_state)
    outputs = _outputs(robot, snap, com_z_error=(2e-4, EPS * 2e-4))
    sol = _qp(robot, clf_rate=rate).solve(snap, ClfProblem(BOTH, outputs))
    clf = ResClf(3, EPS, rate)
    V, V_dot = _v_dot_of_v(clf, outputs, sol, snap)
    expected = {"theory": EPS / (1 + np.sqrt(3)), "eq33": EPS, "source": EPS * clf.normalization}
    assert clf.rate == pytest.approx(expected[rate], rel=1e-9)
    assert sol.delta * clf.normalization <= 1e-9  # zero to solver precision (its units)
    # The error grows (y_dot = epsilon y): the row binds at every rate, V_dot = -rate V.
    assert V_dot / V == pytest.approx(-clf.rate, rel=1e-2)


def test_delta_is_never_negative(robot, stance_state):
    """Just off target the linear cost p_1 delta pulls delta down: delta >= 0 must stop it (a
    negative delta would tighten the CLF row and raise the torques)."""
    snap = robot.evaluate(stance_state)
    outputs = _outputs(robot, snap, com_z_error=(1e-4, 0.0))
    sol = _qp(robot).solve(snap, ClfProblem(BOTH, outputs))
    assert sol.result.ok
    assert sol.delta >= -1e-9


def test_one_torque_row_per_actuator(robot, stance_state):
    """Every actuator has its own |u_i| <= u_max row (none missing, none doubled)."""
    qp = _qp(robot, torque_limit=7.0)
    snap = robot.evaluate(stance_state)
    blocks = qp.assemble(snap, ClfProblem(BOTH, _outputs(robot, snap)))
    nu = robot.B.shape[1]
    for i in range(nu):
        e_i = np.zeros(nu + 1)
        e_i[i] = 1.0
        rows = np.flatnonzero(np.all(np.isclose(blocks.A, e_i), axis=1))
        assert len(rows) == 1, f"actuator {i}"
        assert blocks.lb[rows[0]] == -7.0 and blocks.ub[rows[0]] == 7.0


def test_the_qp_enforces_the_normal_force_cap(robot, stance_state):
    """fz_max caps the planned normal force of that sole in the solved QP, not only in the
    contact decision; the other foot takes the rest of the weight."""
    snap = robot.evaluate(stance_state)
    sol = _qp(robot).solve(snap, ClfProblem(BOTH, _outputs(robot, snap), {"left": 20.0}))
    assert sol.result.ok
    weight = robot.plant.CalcTotalMass(robot.context) * 9.81
    assert 19.9 <= sol.wrenches["left"][1] <= 20.0 + 1e-6  # the cap binds
    assert sol.wrenches["right"][1] == pytest.approx(weight - 20.0, abs=0.1)


def test_contact_rows_damp_a_moving_sole(robot, stance_state):
    """J v_dot + Jdot_v = -k_d J v for the supporting soles, checked with the soles moving."""
    rng = np.random.default_rng(3)
    state = stance_state.copy()
    nq = len(state) - robot.nv
    state[nq:] = 0.3 * rng.normal(size=robot.nv)
    snap = robot.evaluate(state)
    dyn = contact_constrained_dynamics(snap, robot.B, BOTH, contact_damping=20.0)
    u = rng.normal(size=robot.B.shape[1])
    J, Jdv = snap.contact_rows(BOTH)
    v_dot = dyn.V_u @ u + dyn.V_0
    np.testing.assert_allclose(J @ v_dot + Jdv, -20.0 * (J @ snap.v), atol=1e-8)
    # The wrenches balance the dynamics: M v_dot + bias = B u + J'F.
    F = dyn.F_u @ u + dyn.F_0
    np.testing.assert_allclose(snap.M @ v_dot + snap.bias, robot.B @ u + J.T @ F, atol=1e-8)


def test_relaxation_weights_are_in_the_source_units(robot, stance_state):
    """The solver's delta is delta / lambda_max(P_eps): p and p_1 are scaled so that the cost
    in the source's delta is p delta^2 + p_1 delta, and the solution reports the raw delta."""
    snap = robot.evaluate(stance_state)
    cfg = ClfQpConfig(relaxation_weight=3.0, exact_penalty=0.5)
    qp = ClfQp(cfg, robot.B, {BOTH: 3}, torque_limits=robot.torque_limits())
    blocks = qp.assemble(snap, ClfProblem(BOTH, _outputs(robot, snap)))
    clf = ResClf(3, cfg.epsilon)
    lam = 1.0 / clf.normalization
    d = blocks.layout.index("delta")
    assert blocks.H[d, d] == pytest.approx(2 * 3.0 * lam**2)
    assert blocks.f[d] == pytest.approx(0.5 * clf.max_multiplier * lam)
    assert blocks.slack_scales["delta"] == pytest.approx(lam)


def test_config_rejects_an_unknown_rate():
    with pytest.raises(ValueError, match="clf_rate"):
        ClfQpConfig(clf_rate="fast")
    assert dataclasses.replace(ClfQpConfig(), clf_rate="source").clf_rate == "source"


def test_on_target_the_outputs_get_their_feed_forward_acceleration(robot, stance_state):
    """A moving robot exactly on its targets (eta = 0) with a target acceleration: the QP plans
    y_ddot = J v_dot + Jdot_v = y_d_ddot (drift Jdot v and feed-forward both enter L_f)."""
    rng = np.random.default_rng(7)
    state = stance_state.copy()
    nq = len(state) - robot.nv
    state[nq + 3 :] = 0.6 * rng.normal(size=robot.nv - 3)
    snap = robot.evaluate(state)
    builder = OutputBuilder(robot, snap)
    y_dot = lambda row: float(row @ snap.v)  # noqa: E731
    builder.com_x((snap.com[0], y_dot(snap.J_com[0]), 0.3))
    builder.com_z((snap.com[1], y_dot(snap.J_com[1]), -0.5))
    builder.torso_pitch((snap.torso_pitch, snap.torso_pitch_rate, 0.2))
    outputs = builder.build()
    np.testing.assert_allclose(outputs.eta, 0.0, atol=1e-12)
    Jdot_v = outputs.bias + np.array([0.3, -0.5, 0.2])  # bias = Jdot v - y_d_ddot
    assert np.max(np.abs(Jdot_v)) > 3e-2  # a drift worth checking
    sol = _qp(robot).solve(snap, ClfProblem(BOTH, outputs))
    assert sol.result.ok
    y_ddot = outputs.J @ sol.v_dot + Jdot_v
    # (to 2e-3: r_u |u|^2 trades a little tracking for smaller torques)
    np.testing.assert_allclose(y_ddot, [0.3, -0.5, 0.2], atol=2e-3)
