"""Output functions of outputs.py / robot_model.py against finite differences, away from rest:
a tilted torso, bent legs, every joint moving; outputs in error coordinates: time targets,
phase targets y_d(tau(q)) against finite differences along a trajectory, relative degree one,
and the stack's layout."""

import numpy as np
import pytest

from drake_biped.control.outputs import OutputBuilder, Phase, phase_error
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
    # Jdot v: the change of J v along the motion with v held (the error's bias, with targets
    # at rest: bias = Jdot v - y_d_ddot = Jdot v).
    np.testing.assert_allclose(out.bias, (plus.J @ v - minus.J @ v) / (2 * h), atol=1e-5)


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


def test_phase_error_matches_finite_differences():
    """e(t) = y(q(t)) - y_d(tau(q(t))) along q(t) = q0 + v0 t + a t^2 / 2, with
    y = sin(q0) q1, tau = c'q and y_d(tau) = tau^3: e_dot = J_e v and e_ddot = J_e a + bias_e."""
    q0, v0, a = np.array([0.3, 1.2]), np.array([0.7, -0.4]), np.array([0.5, 0.9])
    c = np.array([0.8, 0.3])

    def at(t):
        q, v = q0 + v0 * t + 0.5 * a * t**2, v0 + a * t
        y = np.sin(q[0]) * q[1]
        J = np.array([np.cos(q[0]) * q[1], np.sin(q[0])])
        # Jdot v = d/dt (J) v
        Jdot_v = -np.sin(q[0]) * q[1] * v[0] ** 2 + 2 * np.cos(q[0]) * v[0] * v[1]
        tau = float(c @ q)
        phase = Phase(tau=tau, J=c, Jdot_v=0.0)
        return q, v, phase_error(y, J, Jdot_v, v, phase, (tau**3, 3 * tau**2, 6 * tau))

    h = 1e-5
    (_, v, (e, e_dot, J_e, bias)) = at(0.0)
    e_p, e_m = at(h)[2][0], at(-h)[2][0]
    assert e_dot == pytest.approx((e_p - e_m) / (2 * h), rel=1e-6)
    assert J_e @ a + bias == pytest.approx((e_p - 2 * e + e_m) / h**2, rel=1e-4)


def test_builder_stacks_relative_degree_one_first(robot, stance_state):
    state = stance_state.copy()
    state[-robot.nv :] = np.linspace(-0.2, 0.3, robot.nv)
    snap = robot.evaluate(state)
    builder = OutputBuilder(robot, snap).com_z((snap.com[1] - 0.01, 0.02, 0.5))
    # The hip's forward velocity (the base x rate) as a relative-degree-one output.
    J_hip = np.zeros(robot.nv)
    J_hip[0] = 1.0
    builder.add_rate("hip_velocity", J_hip @ snap.v, J_hip, 0.0, (0.1, 0.0))
    phase = Phase(tau=0.5, J=J_hip, Jdot_v=0.0)
    builder.add_phase(
        "torso_of_tau", snap.torso_pitch, robot.torso_pitch_jacobian(), 0.0, phase, (0.0, 0.2, 0.0)
    )
    out = builder.build()
    assert out.names == ["hip_velocity", "com_z", "torso_of_tau"]
    assert (out.num_rd1, out.num_outputs) == (1, 2)
    v = snap.v
    e1 = J_hip @ v - 0.1
    e_com, e_com_dot = 0.01, snap.J_com[1] @ v - 0.02
    J_torso = robot.torso_pitch_jacobian() - 0.2 * J_hip
    np.testing.assert_allclose(
        out.eta, [e1, e_com, snap.torso_pitch, e_com_dot, J_torso @ v], atol=1e-12
    )
    np.testing.assert_allclose(out.J[2], J_torso)
    np.testing.assert_allclose(out.bias[1], snap.com_Jdot_v[1] - 0.5)
