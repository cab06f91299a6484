"""The core is ready for the human-inspired CLF-QP (eqs. 5-7, 50): the outputs of
human_inspired/outputs.py go into the OutputBuilder as one relative-degree-one output (hip
velocity) and five relative-degree-two outputs with targets in the phase tau(q), and the
CLF-QP solves them with the mixed-relative-degree RES-CLF, on the heavier model."""

import numpy as np
import pytest

from drake_biped.control.clf import ResClf
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.outputs import OutputBuilder, Phase
from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired.cwf import cwf, cwf_ddot, cwf_dot
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.outputs import OUTPUT_NAMES, HumanOutputs, PhaseParams
from drake_biped.pose import standing_pose

MODEL = "package://drake_biped/amber3_human.urdf"
ALPHA = np.array([[0.1, 6.0, 0.05, -0.5, 0.2 + 0.05 * i] for i in range(5)])


@pytest.fixture(scope="module")
def setup():
    robot = RobotModel(MODEL)
    human = HumanOutputs(read_geometry(MODEL), robot.indices)
    rng = np.random.default_rng(3)
    q = standing_pose(robot.plant, 0.85, 0.0)
    state = np.concatenate([q, 0.3 * rng.normal(size=robot.nv)])
    return robot, human, state


def human_stack(robot, human, snap, params, stance="left"):
    """The human-inspired outputs of eq. 50 through the builder: the hip velocity (relative
    degree one) and the five outputs with y_d(tau(q)), tau = (c_p q - p_hip^+) / v_hip."""
    c_p, C2 = human.hip_row(stance), human.actual_rows(stance)
    phase = Phase(tau=params.tau(float(c_p @ snap.q)), J=c_p / params.v_hip, Jdot_v=0.0)
    d, d1, d2 = (f(params.alpha, phase.tau) for f in (cwf, cwf_dot, cwf_ddot))
    builder = OutputBuilder(robot, snap)
    builder.add_rate("hip_velocity", float(c_p @ snap.v), c_p, 0.0, (params.v_hip, 0.0))
    for i, name in enumerate(OUTPUT_NAMES):  # linear in q: Jdot_v = 0
        builder.add_phase(name, float(C2[i] @ snap.q), C2[i], 0.0, phase, (d[i], d1[i], d2[i]))
    return builder.build()


def test_builder_reproduces_eq_50(setup):
    robot, human, state = setup
    snap = robot.evaluate(state)
    params = PhaseParams(ALPHA, v_hip=0.4, p_hip_plus=-0.1)
    out = human_stack(robot, human, snap, params)
    ref = human.evaluate(snap.q, snap.v, "left", params)
    assert (out.num_rd1, out.num_outputs) == (1, 5)
    # eta = [y1; y2; y2_dot] with the phase's share in J2, and the biases of eq. 50.
    np.testing.assert_allclose(out.eta, np.concatenate([[ref.y1], ref.y2, ref.J2 @ snap.v]))
    np.testing.assert_allclose(out.J, np.vstack([ref.J1, ref.J2]), atol=1e-12)
    np.testing.assert_allclose(out.bias, np.concatenate([[0.0], ref.Jdot_v2]), atol=1e-12)


def test_the_clf_qp_solves_the_human_inspired_outputs(setup):
    robot, human, state = setup
    snap = robot.evaluate(state)
    params = PhaseParams(ALPHA, v_hip=0.4, p_hip_plus=-0.1)
    out = human_stack(robot, human, snap, params)
    config = ClfQpConfig()  # torque limits: the model's (300 N m)
    qp = ClfQp(config, robot.B, {("left",): (1, 5)}, torque_limits=robot.torque_limits())
    sol = qp.solve(snap, ClfProblem(("left",), out))
    assert sol.ok, sol.result.status
    clf = ResClf(5, config.epsilon, num_rd1=1)
    V, LfV, LgV = clf.evaluate(out.eta)
    mu = out.J @ sol.v_dot + out.bias  # [y1_dot; y2_ddot] planned
    # Eq. 33 with the mixed CLF holds (relaxed by the solution's delta at most).
    assert LfV + LgV @ mu <= -clf.rate * V + sol.delta + 1e-6 * max(1.0, V)
    assert sol.V == pytest.approx(V)
