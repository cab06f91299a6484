"""The centroidal momentum (eqs. 38-46, 53-54) and its CLF term with its own slack (eqs. 55-61),
on a moving robot: against Drake's spatial momentum, against finite differences, in the QP."""

import numpy as np
import pytest

from drake_biped.control.angular_momentum import (
    AngularMomentumClf,
    CentroidalMomentum,
    CentroidalMomentumMatrix,
)
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.pose import standing_pose

HUMAN_MODEL = "package://drake_biped/amber3_human.urdf"


@pytest.fixture(scope="module", params=["set A", "set B"])
def any_robot(request, robot):
    return robot if request.param == "set A" else RobotModel(HUMAN_MODEL)


def random_states(robot, count=5, seed=7):
    """Random states with the hip up and every velocity of order 1 (base pitch included)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        x = rng.normal(size=robot.indices.nq + robot.nv)
        x[robot.indices.base_z] += 1.0
        yield x


def test_the_matrix_gives_drakes_momentum_about_the_com(any_robot):
    """A^G v (eq. 46), both its angular and its linear rows, is Drake's spatial momentum about
    the COM, and A_k is the per-body sum of eqs. 38-45."""
    plant, ctx = any_robot.plant, any_robot.context
    matrix, per_body = CentroidalMomentumMatrix(any_robot), CentroidalMomentum(any_robot)
    for x in random_states(any_robot):
        h = matrix.evaluate(any_robot.evaluate(x))
        plant.SetPositionsAndVelocities(ctx, x)
        drake = plant.CalcSpatialMomentumInWorldAboutPoint(
            ctx, plant.CalcCenterOfMassPositionInWorld(ctx)
        )
        v = x[any_robot.indices.nq :]
        assert h.A_k @ v == pytest.approx(drake.rotational()[1], abs=1e-10)
        assert h.k == pytest.approx(drake.rotational()[1], abs=1e-10)
        np.testing.assert_allclose(h.A_l @ v, drake.translational()[::2], atol=1e-10)
        np.testing.assert_allclose(h.L, drake.translational()[::2], atol=1e-10)
        np.testing.assert_allclose(h.A_k, per_body.evaluate(x)[1], atol=1e-10)


def test_the_bias_is_the_rate_of_momentum_at_constant_velocity(any_robot):
    """A-dot^G v: d/dt of A^G(q + v t) v at t = 0 (v_dot = 0), central differences; and the
    per-body reference's bias_k."""
    matrix, per_body = CentroidalMomentumMatrix(any_robot), CentroidalMomentum(any_robot)
    nq = any_robot.indices.nq
    for x in random_states(any_robot, seed=11):
        q, v = x[:nq], x[nq:]

        def h_at(t, q=q, v=v):
            return matrix.evaluate(any_robot.evaluate(np.concatenate([q + v * t, v])))

        dt = 1e-6
        h, ahead, behind = h_at(0.0), h_at(dt), h_at(-dt)
        scale = 1.0 + abs(h.bias_k)
        assert (ahead.k - behind.k) / (2 * dt) == pytest.approx(h.bias_k, abs=1e-6 * scale)
        np.testing.assert_allclose(
            (ahead.L - behind.L) / (2 * dt), h.bias_l, atol=1e-6 * (1 + np.abs(h.bias_l).max())
        )
        assert h.bias_k == pytest.approx(per_body.evaluate(x)[2], abs=1e-9 * scale)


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
    term = AngularMomentumClf(CentroidalMomentumMatrix(robot), rate=10.0, relaxation_weight=1.0)
    qp = ClfQp(ClfQpConfig(), robot.B, {BOTH: 2}, (term,), robot.torque_limits())
    assert qp.layout.names == ("u", "delta", "delta_k")
    snap = robot.evaluate(stance_state)
    outputs = OutputBuilder(robot, snap).com_z((snap.com[1], 0, 0)).torso_pitch((0, 0, 0)).build()
    sol = qp.solve(snap, ClfProblem(BOTH, outputs, targets={"delta_k": (2.0, 0.0)}))
    assert sol.ok, sol.result.status
    h = term.momentum.evaluate(snap)
    k, k_dot = h.k, h.A_k @ sol.v_dot + h.bias_k
    V = (k - 2.0) ** 2
    assert sol.values["delta_k"] == pytest.approx(V)
    assert 2 * (k - 2.0) * k_dot <= -10.0 * V + sol.slacks["delta_k"] + 1e-6
    assert sol.slacks["delta_k"] >= -1e-9
    assert k_dot > 0  # pushed towards R
