"""Named column blocks of a QP (qp_layout.py) and a CLF-QP with a second CLF term."""

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig, ClfRow, ClfTerm
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.qp_layout import QpLayout


def test_blocks_and_embedding():
    small = QpLayout([("u", 3), ("delta", 1)])
    big = QpLayout([("u", 3), ("y", 4), ("delta", 1), ("g", 1)])
    assert big["y"] == slice(3, 7) and big.index("delta") == 7 and big.size == 9
    np.testing.assert_array_equal(small.indices_in(big), [0, 1, 2, 7])
    with pytest.raises(KeyError, match="no block 'w'.*u, y, delta, g"):
        big["w"]
    with pytest.raises(ValueError, match="appears twice"):
        QpLayout([("u", 1), ("u", 2)])
    with pytest.raises(ValueError, match="size 3 here, 2 there"):
        QpLayout([("u", 3)]).indices_in(QpLayout([("u", 2)]))


class _TorsoRateClf(ClfTerm):
    """A second Lyapunov condition with its own slack, like eq. 59's on the angular momentum:
    V_k = (w - w_d)^2 of the torso's pitch rate w, whose derivative is affine in u:
    V_k_dot = 2 (w - w_d) (J_w (V_u u + V_0)) <= -gamma V_k + delta_k."""

    slack = "delta_k"

    def __init__(self, robot, gamma: float = 10.0, p: float = 1.0):
        self.J = robot.torso_pitch_jacobian()
        self.gamma, self.p = gamma, p

    def row(self, snap, dyn, problem):
        w_d = problem.targets["delta_k"]
        e = float(self.J @ snap.v) - w_d
        V = e * e
        return ClfRow(
            V=V,
            a=2 * e * (self.J @ dyn.V_u),
            ub=-self.gamma * V - 2 * e * (self.J @ dyn.V_0),
            slack_hessian=2 * self.p,
            slack_linear=0.0,
        )


def test_a_second_clf_term_brings_its_row_and_slack(robot, stance_state):
    config = ClfQpConfig(torque_limit=30.0)
    term = _TorsoRateClf(robot)
    qp = ClfQp(config, robot.B, {BOTH: 2}, terms=(term,))
    assert qp.layout.names == ("u", "delta", "delta_k")
    rows = qp.row_layout(BOTH)
    assert rows.names[:4] == (
        "clf_delta",
        "delta_nonnegative",
        "clf_delta_k",
        "delta_k_nonnegative",
    )
    state = stance_state.copy()
    state[-robot.nv :] = 0.0
    snap = robot.evaluate(state)
    outputs = OutputBuilder(robot, snap).com_z((snap.com[1], 0, 0)).torso_pitch((0, 0, 0)).build()
    # Ask the torso to spin at 1 rad/s now: V_k = 1, the row needs V_k_dot <= -10 + delta_k.
    sol = qp.solve(snap, ClfProblem(BOTH, outputs, targets={"delta_k": 1.0}))
    assert sol.ok
    assert set(sol.slacks) == {"delta", "delta_k"} and sol.values["delta_k"] == pytest.approx(1.0)
    w_ddot = float(term.J @ sol.v_dot)
    # The row holds: 2 (0 - 1) w_ddot <= -10 + delta_k, with delta_k >= 0 from its own row.
    assert -2 * w_ddot <= -10 + sol.slacks["delta_k"] + 1e-6
    assert sol.slacks["delta_k"] >= -1e-9
    assert w_ddot > 0  # the torso is pushed towards the asked rate
    blocks = qp.assemble(snap, ClfProblem(BOTH, outputs, targets={"delta_k": 1.0}))
    k = qp.layout.index("delta_k")
    assert blocks.H[k, k] == 2.0 and blocks.A[rows.index("clf_delta_k"), k] == -1.0
