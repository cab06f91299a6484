"""Output functions of outputs.py / robot_model.py against finite differences, away from rest:
a tilted torso, bent legs, every joint moving."""

import numpy as np
import pytest

from drake_biped.outputs import OutputBuilder
from drake_biped.pose import standing_pose


def _outputs(robot, state):
    snap = robot.evaluate(state)
    zero = np.zeros(3)
    builder = OutputBuilder(robot, snap).com_x((0.0, 0.0, 0.0)).com_z((0.0, 0.0, 0.0))
    builder.torso_pitch((0.0, 0.0, 0.0))
    return builder.sole("left", zero, zero, zero).sole("right", zero, zero, zero).build()


@pytest.fixture(scope="module")
def moving_state(robot):
    rng = np.random.default_rng(6)
    q = standing_pose(robot.plant, 0.80, 0.03)
    q[robot.indices.base_pitch] = 0.2  # the torso tilted forward by 0.2 rad
    q[3:] += 0.1 * rng.normal(size=len(q) - 3)
    return np.concatenate([q, 0.7 * rng.normal(size=robot.nv)])


def test_jacobians_and_bias_match_finite_differences(robot, moving_state):
    nq = len(moving_state) - robot.nv
    q, v = moving_state[:nq], moving_state[nq:]
    robot.plant.SetPositionsAndVelocities(robot.context, moving_state)
    q_dot = robot.plant.MapVelocityToQDot(robot.context, v)
    out = _outputs(robot, moving_state)
    h = 1e-6
    plus = _outputs(robot, np.concatenate([q + h * q_dot, v]))
    minus = _outputs(robot, np.concatenate([q - h * q_dot, v]))
    np.testing.assert_allclose(out.J @ v, (plus.y - minus.y) / (2 * h), atol=1e-6)
    # Jdot v: the change of J v along the motion with v held.
    np.testing.assert_allclose(out.Jdot_v, (plus.J @ v - minus.J @ v) / (2 * h), atol=1e-5)


def test_sole_pitch_is_the_sole_frames_angle(robot, moving_state):
    """The sole pitch (about -y) against the sole frame's orientation in the world, with the
    torso tilted: the torso's angle is part of it."""
    snap = robot.evaluate(moving_state)
    plant = robot.plant
    for leg, kin in snap.soles.items():
        frame = plant.GetFrameByName(f"{leg}_sole")
        R = plant.CalcRelativeTransform(robot.context, plant.world_frame(), frame).rotation()
        x_axis = R.matrix()[:, 0]
        pitch = np.arctan2(x_axis[2], x_axis[0])  # about -y: a raised toe is a positive angle
        assert kin.pose[2] == pytest.approx(pitch, abs=1e-9)
