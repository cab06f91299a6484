"""The plastic impact map: momentum balance about the landing sole, the sole at rest after it."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.impact import impact_map, plastic_impact, relabel
from drake_biped.human_inspired.outputs import HumanOutputs, PhaseParams

MODEL = "package://drake_biped/amber3_human.urdf"


@pytest.fixture(scope="module")
def robot():
    return RobotModel(MODEL)


def pre_impact_state(robot) -> np.ndarray:
    """Right foot swinging down onto the ground ahead of the left (stance) foot."""
    rng = np.random.default_rng(3)
    q = np.zeros(robot.indices.nq)
    q[list(robot.indices.joint_q)] = [-0.3, -0.1, 0.4, 0.35, -0.3, -0.05]
    q[robot.indices.base_z] = 0.85
    v = rng.uniform(-1.5, 1.5, robot.nv)
    return np.concatenate([q, v])


def momentum_about(plant: MultibodyPlant, context, state, point) -> np.ndarray:
    """(L_y, p_x, p_z): angular momentum about `point` and linear momentum, in the plane."""
    plant.SetPositionsAndVelocities(context, state)
    h = plant.CalcSpatialMomentumInWorldAboutPoint(context, point)
    return np.array([h.rotational()[1], h.translational()[0], h.translational()[2]])


@pytest.mark.parametrize("rows", ["flat", "point"])
def test_impact_balances_momentum_about_the_landing_sole(robot, rows):
    x_minus = pre_impact_state(robot)
    nq = robot.indices.nq
    result = plastic_impact(robot, x_minus, "right", rows=rows)
    x_plus = np.concatenate([x_minus[:nq], result.v_plus])
    sole = robot.evaluate(x_plus).soles["right"]
    point = np.array([sole.pose[0], 0.0, sole.pose[1]])
    plant, context = robot.plant, robot.plant.CreateDefaultContext()
    before = momentum_about(plant, context, x_minus, point)
    after = momentum_about(plant, context, x_plus, point)
    moment = result.impulse[2] if rows == "flat" else 0.0  # M_y about +y
    np.testing.assert_allclose(after - before, [moment, *result.impulse[:2]], atol=1e-9)
    if rows == "point":  # no moment impulse: angular momentum about the point is conserved
        assert after[0] == pytest.approx(before[0], abs=1e-9)
    else:
        assert abs(moment) > 1e-3  # the flat foot does take a moment
    # The landing sole stops (all of it, or its point), the other one is free.
    np.testing.assert_allclose(sole.J[: len(result.impulse)] @ result.v_plus, 0.0, atol=1e-10)
    assert np.linalg.norm(sole.J @ x_minus[nq:]) > 0.1
    # A plastic impact dissipates energy.
    kinetic = [0.5 * x[nq:] @ robot.evaluate(x).M @ x[nq:] for x in (x_minus, x_plus)]
    assert kinetic[1] < kinetic[0]


def test_impact_map_relabels_the_legs(robot):
    x_minus = pre_impact_state(robot)
    x_plus, result = impact_map(robot, x_minus, "right")
    idx = robot.indices
    # The landing (right) leg now carries the left label, with its sole at rest.
    np.testing.assert_allclose(x_plus[list(idx.joint_q[:3])], x_minus[list(idx.joint_q[3:])])
    left = robot.evaluate(x_plus).soles["left"]
    np.testing.assert_allclose(left.J @ x_plus[idx.nq :], 0.0, atol=1e-10)
    np.testing.assert_allclose(relabel(x_plus, idx)[idx.nq :], result.v_plus)


def test_outputs_follow_the_relabelling(robot):
    outputs = HumanOutputs(read_geometry(MODEL), robot.indices)
    params = PhaseParams(alpha=np.full((5, 5), 0.1), v_hip=0.5, p_hip_plus=-0.1)
    x = pre_impact_state(robot)
    nq = robot.indices.nq
    a = outputs.evaluate(x[:nq], x[nq:], "right", params)
    swapped = relabel(x, robot.indices)
    b = outputs.evaluate(swapped[:nq], swapped[nq:], "left", params)
    np.testing.assert_allclose(a.y2, b.y2)
    np.testing.assert_allclose(a.J2 @ x[nq:], b.J2 @ swapped[nq:])
