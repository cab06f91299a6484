"""The standing RES-CLF-QP on fixed inputs: FixValue + one discrete update."""

import dataclasses

import numpy as np
import pytest

from drake_biped.clf_qp import ClfQpConfig
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.systems.clf_qp_controller import DIAGNOSTICS, ClfQpController

G = 9.81


def _tick(controller, state, com_reference=None):
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, state)
    if com_reference is not None:
        controller.get_com_reference_input_port().FixValue(context, com_reference)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    u = values.get_vector(0).value().copy()
    diag = dict(zip(DIAGNOSTICS, values.get_vector(1).value(), strict=True))
    sol = controller.solve_for(context)
    if diag["qp_ok"]:
        np.testing.assert_allclose(u, sol.u, atol=1e-9)  # the tick emits what solve_for reports
    return u, diag, sol


@pytest.fixture(scope="module", params=["clarabel", "osqp"])
def controller(request):
    return ClfQpController(DEFAULT_MODEL, ClfQpConfig(solver=request.param))


def test_ports(controller):
    assert controller.get_input_port(0).get_name() == "robot_state"
    assert controller.get_input_port(0).size() == 18
    assert controller.GetInputPort("com_reference").size() == 3
    assert controller.GetInputPort("foot_wrench").size() == 6
    assert controller.GetOutputPort("output_tracking").size() == 18
    assert controller.GetOutputPort("actuation").size() == 6
    assert controller.GetOutputPort("diagnostics").size() == len(DIAGNOSTICS)


def test_holds_the_robot_at_rest(controller, robot, stance_state):
    snap = robot.evaluate(stance_state)
    ref = np.array([snap.com[0], 0.0, 0.0])
    u, diag, sol = _tick(controller, stance_state, ref)
    assert diag["qp_ok"] == 1.0 and diag["num_failures"] == 0
    assert diag["clf_value"] == pytest.approx(0.0, abs=1e-12)
    weight = robot.plant.CalcTotalMass(robot.context) * G
    total_fz = sum(w[1] for w in sol.wrenches.values())
    assert total_fz == pytest.approx(weight, rel=1e-3)
    # At rest on target: no acceleration of the COM.
    np.testing.assert_allclose(snap.J_com @ sol.v_dot + snap.com_Jdot_v, 0.0, atol=1e-3)
    assert np.all(np.abs(u) < controller.config.torque_limit)


def test_far_target_saturates_within_limits(controller, stance_state):
    robot = controller.robot
    snap = robot.evaluate(stance_state)
    # Ask for the COM 20 cm ahead: the QP must respect torque, friction and ZMP rows.
    ref = np.array([snap.com[0] + 0.2, 0.0, 0.0])
    u, diag, sol = _tick(controller, stance_state, ref)
    cfg = controller.config
    assert diag["qp_ok"] == 1.0
    assert np.all(np.abs(u) <= cfg.torque_limit + 1e-4)
    binding = []
    for fx, fz, my in sol.wrenches.values():
        zmp = -my / fz
        assert cfg.zmp_back - 1e-4 <= zmp <= cfg.zmp_front + 1e-4
        assert abs(fx) <= cfg.friction * fz + 1e-3
        assert fz >= cfg.min_normal_force - 1e-4
        binding.append(min(abs(zmp - cfg.zmp_back), abs(zmp - cfg.zmp_front)))
    torque_binds = np.max(np.abs(u)) > cfg.torque_limit - 1e-3
    assert torque_binds or min(binding) < 1e-4, "a limit must bind for so far a target"
    assert diag["clf_relaxation"] > 0.0  # the CLF condition had to be relaxed


def test_infeasible_qp_holds_last_torques_and_counts(stance_state):
    # 1000 N under each foot cannot be pushed with 30 N m joints: the QP is infeasible.
    config = dataclasses.replace(ClfQpConfig(), min_normal_force=1000.0)
    controller = ClfQpController(DEFAULT_MODEL, config)
    u, diag, sol = _tick(controller, stance_state)
    assert diag["qp_ok"] == 0.0
    assert diag["num_failures"] == 1.0
    np.testing.assert_array_equal(u, np.zeros(6))  # the held (initial) torques, never NaN


def test_bad_period():
    with pytest.raises(ValueError, match="period must be positive"):
        ClfQpController(DEFAULT_MODEL, ClfQpConfig(), period=0.0)


def test_standing_target_is_captured_once(stance_state):
    """The COM target is the COM of the first tick: after the robot drifts 1 cm the target stays
    where it was, so the controller pulls the COM back."""
    from drake_biped.controller_io import TRACKED

    controller = ClfQpController(DEFAULT_MODEL, ClfQpConfig())
    context = controller.CreateDefaultContext()
    port = controller.get_robot_state_input_port()
    port.FixValue(context, stance_state)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    com0 = controller.robot.evaluate(stance_state).com.copy()
    moved = stance_state.copy()
    moved[0] += 0.01  # the base (and the COM) 1 cm forward
    port.FixValue(context, moved)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    tracking = controller.GetOutputPort("output_tracking").Eval(context)
    k, i = len(TRACKED), TRACKED.index("com_x")
    assert tracking[k + i] == pytest.approx(com0[0], abs=1e-12)  # desired: the first COM
    assert tracking[i] == pytest.approx(com0[0] + 0.01, abs=1e-9)  # actual: moved
