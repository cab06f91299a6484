"""The unified QP's opt-in capture_penalty: the MPC's equality rows priced by L1 slacks."""

import dataclasses

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.unified_qp import UnifiedQp

H = 0.001  # control period [s]
T_DS, T_SS = 0.5, 2.0  # mid initial double support, mid-swing of the right foot [s]
PENALTY = 1000.0  # [1/m]


def _moving(robot, snap, vx):
    state = np.concatenate([snap.q, snap.v])
    state[len(snap.q)] = vx  # base x velocity [m/s] of the planar joint
    return robot.evaluate(state)


def _problem(robot, snap, stance):
    builder = OutputBuilder(robot, snap).com_z((snap.com[1], 0.0, 0.0))
    builder.torso_pitch((0.0, 0.0, 0.0))
    if stance != BOTH:
        p = snap.soles["right"].pose
        builder.sole("right", p, np.zeros(3), np.zeros(3))
    return ClfProblem(stance, builder.build())


def _qps(robot, setup, terminal):
    _, schedule, mpc, clf = setup
    mpc = dataclasses.replace(mpc, terminal_constraints=terminal)
    hard = UnifiedQp(clf, robot.B, mpc, schedule, H)
    soft = UnifiedQp(clf, robot.B, mpc, schedule, H, capture_penalty=PENALTY)
    return hard, soft


@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
def test_a_feasible_tick_is_solved_as_with_the_hard_rows(robot, at_rest, terminal):
    hard, soft = _qps(robot, at_rest, terminal)
    assert soft.num_vars == hard.num_vars + 2 * hard.structure.num_eq
    snap = _moving(robot, at_rest[0], 0.4)  # the front bound binds (test_unified_qp.py)
    a, b = (
        qp.solve(snap, _problem(robot, snap, BOTH), T_DS, float(snap.com[0])) for qp in (hard, soft)
    )
    assert a.ok and b.ok, (a.result.status, b.result.status)
    np.testing.assert_allclose(b.capture_slack, 0.0, atol=1e-7)
    np.testing.assert_allclose(a.capture_slack, 0.0, atol=0.0)
    np.testing.assert_allclose(b.U, a.U, atol=1e-5)
    np.testing.assert_allclose(b.u, a.u, atol=1e-4)


@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
def test_an_uncapturable_state_fails_hard_and_is_solved_soft(robot, at_rest, terminal):
    """The COM at 1 m/s in single support: no ZMP plan inside the bounds meets the MPC's rows."""
    hard, soft = _qps(robot, at_rest, terminal)
    snap = _moving(robot, at_rest[0], 1.0)
    problem = _problem(robot, snap, ("left",))
    zmp_state = float(snap.com[0])
    a = hard.solve(snap, problem, T_SS, zmp_state)
    assert not a.ok and a.result.status.startswith("kInfeasibleConstraints")
    b = soft.solve(snap, problem, T_SS, zmp_state)
    assert b.ok, b.result.status  # ok includes the plan's ZMP inside its bounds
    assert b.com_accel == pytest.approx(b.lipm_accel, abs=1e-6)  # synthesis still exact
    mpc = b.mpc
    assert np.max(np.abs(b.capture_slack)) > 1e-3
    # The rows hold with their slacks: row(U) + (s+ - s-) = b_eq.
    np.testing.assert_allclose(mpc.A_eq @ b.U + b.capture_slack, mpc.b_eq, atol=1e-7)
    plan = mpc.predict(b.U)
    assert np.max(plan[1:, 2] - mpc.zmp_hi) > -1e-4, "the plan leans on the front bound"


def test_bad_penalty(robot, at_rest):
    _, schedule, mpc, clf = at_rest
    for p in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="capture_penalty"):
            UnifiedQp(clf, robot.B, mpc, schedule, H, capture_penalty=p)


def test_the_study_scenario_differs_from_the_walk_only_by_the_penalty():
    from pathlib import Path

    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario, validate

    root = Path(__file__).resolve().parents[1]
    study = load_scenario(root / "diagrams" / "studies" / "unified_qp_capture_penalty.yaml")
    base = load_scenario(root / "diagrams" / "unified_qp.yaml")
    assert study.task.capture_penalty == PENALTY and base.task.capture_penalty is None
    hard = dataclasses.replace(study.task, capture_penalty=None)
    # (repr: Drake's config objects compare by identity)
    assert repr(dataclasses.replace(study, name=base.name, task=hard)) == repr(base)
    assert build_diagram(study).controller.task.qp.capture_penalty == PENALTY
    bad = dataclasses.replace(study, task=dataclasses.replace(study.task, capture_penalty=-1.0))
    with pytest.raises(ValueError, match="capture_penalty"):
        validate(bad, "test")
