"""The centroidal angular momentum (eqs. 53-54) and its CLF term with its own slack (eqs. 55-61),
on a moving robot: against Drake's spatial momentum, against finite differences, in the QP."""

import numpy as np
import pytest

from drake_biped.control.angular_momentum import AngularMomentumClf, CentroidalMomentum
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.pose import standing_pose


@pytest.fixture(scope="module")
def moving(robot):
    rng = np.random.default_rng(2)
    q = standing_pose(robot.plant, 0.80, 0.03)
    q[robot.indices.base_pitch] = 0.2
    return q, rng.normal(size=robot.nv), rng.normal(size=robot.nv)


def test_momentum_matches_drake_and_its_derivative(robot, moving):
    q, v, a = moving
    momentum = CentroidalMomentum(robot)
    k, A, bias = momentum.evaluate(np.concatenate([q, v]))
    plant, ctx = robot.plant, robot.context
    plant.SetPositionsAndVelocities(ctx, np.concatenate([q, v]))
    h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, plant.CalcCenterOfMassPositionInWorld(ctx))
    assert k == pytest.approx(h.rotational()[1], rel=1e-12)
    assert A @ v == pytest.approx(k, rel=1e-12)

    def k_at(t):  # along q(t) = q + v t + a t^2 / 2 (q_dot = v for this planar model)
        state = np.concatenate([q + v * t + 0.5 * a * t * t, v + a * t])
        return momentum.evaluate(state)[0]

    h_t = 1e-5
    assert (k_at(h_t) - k_at(-h_t)) / (2 * h_t) == pytest.approx(A @ a + bias, rel=1e-6)


def test_the_momentum_clf_brings_its_row_and_slack(robot, moving, stance_state):
    """Standing, the momentum asked to be 2 kg m^2/s: the row V_k_dot <= -rate V_k + delta_k
    holds in the solution with delta_k >= 0, beside the output CLF and its delta."""
    term = AngularMomentumClf(CentroidalMomentum(robot), rate=10.0, relaxation_weight=1.0)
    qp = ClfQp(ClfQpConfig(), robot.B, {BOTH: 2}, (term,), robot.torque_limits())
    assert qp.layout.names == ("u", "delta", "delta_k")
    snap = robot.evaluate(stance_state)
    outputs = OutputBuilder(robot, snap).com_z((snap.com[1], 0, 0)).torso_pitch((0, 0, 0)).build()
    sol = qp.solve(snap, ClfProblem(BOTH, outputs, targets={"delta_k": (2.0, 0.0)}))
    assert sol.ok, sol.result.status
    k, A, bias = term.momentum.evaluate(stance_state)
    k_dot = A @ sol.v_dot + bias
    V = (k - 2.0) ** 2
    assert sol.values["delta_k"] == pytest.approx(V)
    assert 2 * (k - 2.0) * k_dot <= -10.0 * V + sol.slacks["delta_k"] + 1e-6
    assert sol.slacks["delta_k"] >= -1e-9
    assert k_dot > 0  # pushed towards R
