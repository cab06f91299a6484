"""The CWF (eq. 49) and the human-inspired outputs (eq. 50): derivatives against finite
differences at random moving states, and the inverse output map."""

import numpy as np
import pytest

from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired.cwf import cwf, cwf_ddot, cwf_dot, cwf_param_jacobian
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.outputs import NUM_OUTPUTS, HumanOutputs, PhaseParams
from drake_biped.model_params import LEGS

MODEL = "package://drake_biped/amber3_human.urdf"
RNG = np.random.default_rng(7)


def random_alpha(n: int = NUM_OUTPUTS) -> np.ndarray:
    return np.column_stack(
        [
            RNG.uniform(-0.3, 0.3, n),
            RNG.uniform(4.0, 10.0, n),
            RNG.uniform(-0.3, 0.3, n),
            RNG.uniform(-2.0, 1.0, n),
            RNG.uniform(-0.5, 0.5, n),
        ]
    )


@pytest.fixture(scope="module")
def robot():
    return RobotModel(MODEL)


@pytest.fixture(scope="module")
def outputs(robot):
    return HumanOutputs(read_geometry(MODEL), robot.indices)


def test_cwf_derivatives_match_finite_differences():
    alpha, t, h = random_alpha(), np.linspace(0.0, 0.6, 7)[:, None], 1e-6
    fd = (cwf(alpha, t + h) - cwf(alpha, t - h)) / (2 * h)
    np.testing.assert_allclose(cwf_dot(alpha, t), fd, atol=1e-6)
    fd2 = (cwf_dot(alpha, t + h) - cwf_dot(alpha, t - h)) / (2 * h)
    np.testing.assert_allclose(cwf_ddot(alpha, t), fd2, atol=1e-5)


def test_cwf_sign_convention_is_the_chapters():
    # eq. (49) as the chapter writes it: exp(+alpha4 t); alpha4 < 0 decays.
    alpha = np.array([1.0, 0.0, 0.0, -2.0, 0.5])
    assert cwf(alpha, 0.5) == pytest.approx(np.exp(-1.0) + 0.5)


def test_cwf_parameter_jacobian_matches_finite_differences():
    alpha, t, h = random_alpha(1)[0], np.linspace(0.0, 0.6, 9), 1e-7
    fd = np.column_stack(
        [(cwf(alpha + h * e, t) - cwf(alpha - h * e, t)) / (2 * h) for e in np.eye(5)]
    )
    np.testing.assert_allclose(cwf_param_jacobian(alpha, t), fd, atol=1e-6)


def random_params() -> PhaseParams:
    return PhaseParams(alpha=random_alpha(), v_hip=RNG.uniform(0.3, 0.9), p_hip_plus=-0.15)


def random_moving_state(robot) -> tuple[np.ndarray, np.ndarray]:
    q = RNG.uniform(-0.5, 0.5, robot.indices.nq)
    q[list(robot.indices.joint_q[1::3])] = RNG.uniform(-1.0, -0.1, 2)  # knees bent
    return q, RNG.uniform(-2.0, 2.0, robot.nv)


@pytest.mark.parametrize("stance", LEGS)
def test_output_jacobians_match_finite_differences(robot, outputs, stance):
    h = 1e-6
    for _ in range(5):
        params, (q, v) = random_params(), random_moving_state(robot)
        out = outputs.evaluate(q, v, stance, params)
        plus = outputs.evaluate(q + h * v, v, stance, params)
        minus = outputs.evaluate(q - h * v, v, stance, params)
        # y2_dot = J2 v, with the phase's dependence on q inside J2.
        np.testing.assert_allclose(out.J2 @ v, (plus.y2 - minus.y2) / (2 * h), atol=1e-6)
        # Jdot_v2 = d/dt (J2(q)) v along the motion.
        np.testing.assert_allclose(
            out.Jdot_v2, (plus.J2 @ v - minus.J2 @ v) / (2 * h), rtol=1e-5, atol=1e-5
        )
        # y1 = p_hip_dot - v_hip, and p_hip_dot = J1 v is the derivative of p_hip.
        p_hip = outputs.hip_row(stance)
        assert out.y1 == pytest.approx(p_hip @ v - params.v_hip)
        assert out.tau_dot == pytest.approx((plus.tau - minus.tau) / (2 * h), rel=1e-6)
        np.testing.assert_allclose(out.J1 @ v, (plus.tau - minus.tau) / (2 * h) * params.v_hip)


def test_linearized_hip_is_close_to_the_exact_hip(robot, outputs):
    # Small angles: p_hip = -(Lt a_st + Ls a_ss) approximates the hip x over the stance ankle.
    q = np.zeros(robot.indices.nq)
    q[list(robot.indices.joint_q)] = [0.3, -0.1, -0.2, -0.1, -0.3, 0.4]  # stance foot flat
    snap = robot.evaluate(np.concatenate([q, np.zeros(robot.nv)]))
    exact = q[robot.indices.base_x] - snap.soles["left"].pose[0]
    assert outputs.hip_row("left") @ q == pytest.approx(exact, abs=3e-3)
    assert abs(outputs.hip_row("left") @ q - exact) > 1e-5  # it is a linearization


@pytest.mark.parametrize("stance", LEGS)
def test_surface_state_inverts_the_output_map(robot, outputs, stance):
    params = random_params()
    for tau, p_dot, p_ddot in ((0.0, 0.5, 0.0), (0.2, 0.7, -1.3), (0.45, 0.2, 2.0)):
        s = outputs.surface_state(tau, p_dot, stance, params, stance_sole_x=0.3, p_hip_ddot=p_ddot)
        out = outputs.evaluate(s.q, s.v, stance, params)
        assert out.tau == pytest.approx(tau)
        np.testing.assert_allclose(out.y2, 0.0, atol=1e-12)
        np.testing.assert_allclose(out.J2 @ s.v, 0.0, atol=1e-12)
        np.testing.assert_allclose(out.J2 @ s.vdot + out.Jdot_v2, 0.0, atol=1e-10)
        assert out.y1 + params.v_hip == pytest.approx(p_dot)
        assert out.J1 @ s.vdot == pytest.approx(p_ddot)
        # The stance sole is flat at (0.3, 0), at rest and not accelerating (plant kinematics).
        sole = robot.evaluate(np.concatenate([s.q, s.v])).soles[stance]
        np.testing.assert_allclose(sole.pose, [0.3, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(sole.J @ s.v, 0.0, atol=1e-12)
        np.testing.assert_allclose(sole.J @ s.vdot + sole.Jdot_v, 0.0, atol=1e-10)
