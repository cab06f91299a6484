"""diagrams/studies/osqp_ticks.py and osqp_closed_loop.py's study-only slack scaling: the rows
counted active, the replay of the recorded OSQP ticks (the project's settings give the closed
loop's solutions again), and the slack equilibrator's scale."""

import numpy as np
from script_modules import load_script

from drake_biped.bench.qp_backends import RecordedQp
from drake_biped.control.qp import equilibrate


def _study(name: str):
    return load_script(f"diagrams/studies/{name}.py")


def test_active_rows_are_the_finite_bounds_that_hold_with_equality():
    ticks = _study("osqp_ticks")
    A = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, -1.0]])
    qp = RecordedQp(
        np.eye(2),
        np.zeros(2),
        A,
        np.array([-np.inf, 0.0, -np.inf, -1.0]),
        np.array([np.inf, 2.0, 3.0, np.inf]),
        np.zeros((0, 2)),
        np.zeros(0),
    )
    # row 0 unbounded both ways (never active), row 1 at its lower bound, row 2 at its upper
    # bound, row 3 inside
    assert ticks.active_rows(qp, np.array([3.0, 0.0])) == [1, 2]
    assert ticks.active_rows(qp, np.array([0.5, 0.5])) == []


def test_replaying_the_project_settings_gives_the_closed_loops_solutions():
    ticks = _study("osqp_ticks")
    solves = ticks.record("stand", 0.05)
    assert len(solves) == 51 and all(s["ok"] for s in solves)
    replayed = ticks.replay(solves, {})
    assert all(ok for ok, *_ in replayed)
    worst = max(
        np.max(np.abs(x - s["x"])) for (_, _, _, x), s in zip(replayed, solves, strict=True)
    )
    assert worst < 1e-9, worst
    # and OSQP's solutions are DAQP's exact ones to its tolerance here
    assert max(np.max(np.abs(s["x"] - s["x_exact"])[:-1]) for s in solves) < 1e-3


def test_the_slack_equilibrator_scales_only_the_slack_columns_further():
    closed_loop = _study("osqp_closed_loop")
    rng = np.random.default_rng(3)
    M = rng.normal(size=(7, 7))
    H = M @ M.T + np.diag([1.0] * 6 + [2e8])
    A = rng.normal(size=(5, 7))
    lb, ub = -np.ones(5), np.ones(5)
    equilibrator = closed_loop._SlackEquilibrator(7, 5, 0.01)
    H_z, f_z, A_z, lb_z, ub_z, d = equilibrator(H, np.ones(7), A, lb, ub)
    d_plain = equilibrate(H, np.ones(7), A, lb, ub)[5]
    np.testing.assert_allclose(d[:6], d_plain[:6], rtol=1e-14)
    np.testing.assert_allclose(d[6], 0.01 * d_plain[6], rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(A_z, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(H_z, H * np.outer(d, d), rtol=1e-14)
    # the same feasible set: A x within the bounds iff A_z (x / d) within the scaled ones
    x = rng.normal(size=7) * 0.01
    row_norms = np.linalg.norm(A * d, axis=1)
    np.testing.assert_allclose(A_z @ (x / d), (A @ x) / row_norms, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ub_z, ub / row_norms, rtol=1e-14)
