"""Tests that kill the survivors of the session2 mutants (tests/mutation/mutants.py,
SESSION2_MUTANTS: this session's new code): fast, on small fixed inputs."""

import math
import types
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.qp import ParametricQp
from drake_biped.model_params import LEGS
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.run import PushRules, RunMonitor
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.human_walking import (
    WALKING_STATE,
    HumanSwitching,
    HumanWalking,
    HumanWalkingTask,
    load_task_gait,
)
from drake_biped.tasks.stand import StandTask


class _SolveSpy:
    """A MathematicalProgram solver that records the initial guess it is handed."""

    def __init__(self, solver):
        self.solver, self.guesses = solver, []

    def Solve(self, prog, guess, options):  # noqa: N802 (Drake's name)
        self.guesses.append(None if guess is None else np.array(guess, dtype=float))
        return self.solver.Solve(prog, guess, options)


def test_osqp_is_warm_started_at_the_callers_point_in_the_scaled_variables():
    """ParametricQp hands OSQP the QP scaled, in z = x / d (`equilibrate`): the warm start it
    passes is the caller's x in those variables, where the program's cost is the caller's."""
    H = np.diag([4e4, 1.0, 1e-2])  # d = diag(H)^-1/2 far from 1
    f = np.array([1.0, -2.0, 0.5])
    A, lb, ub = np.array([[1.0, 1.0, 1.0]]), np.array([-1.0]), np.array([1.0])
    qp = ParametricQp(3, 1, 0, "osqp", fallback=None)
    qp.update(H, f, A, lb, ub)
    spy = qp._solver = _SolveSpy(qp._solver)
    x = np.array([0.01, 0.5, -0.2])
    assert qp.solve(x).ok
    (z,) = spy.guesses
    cost = qp.prog.GetAllCosts()[0].evaluator()
    np.testing.assert_allclose(cost.Eval(z), [0.5 * x @ H @ x + f @ x], rtol=1e-12)


def test_scale_false_hands_the_program_the_callers_numbers():
    """ParametricQp(scale=False) (the studies' unscaled QP): the program's variables are x
    itself and its cost the caller's; the solution the scaled one's."""
    H = np.diag([4e4, 1.0, 1e-2])
    f = np.array([1.0, -2.0, 0.5])
    A, lb, ub = np.array([[1.0, 1.0, 1.0]]), np.array([-1.0]), np.array([1.0])
    x = np.array([0.01, 0.5, -0.2])
    results = {}
    for scale in (False, True):
        qp = ParametricQp(3, 1, 0, "clarabel", fallback=None, scale=scale)
        qp.update(H, f, A, lb, ub)
        cost = qp.prog.GetAllCosts()[0].evaluator()
        exact = cost.Eval(x)[0] == pytest.approx(0.5 * x @ H @ x + f @ x, rel=1e-12)
        assert exact == (not scale)  # scaled, the program's variables are x / d
        results[scale] = qp.solve()
        assert results[scale].ok
    np.testing.assert_allclose(results[False].x, results[True].x, rtol=1e-6, atol=1e-8)


def test_a_tick_stores_its_solution_as_the_next_warm_start(stance_state):
    """The controller's state keeps the tick's QP solution (warm_start block): the update
    written in place, not a rebound name."""
    controller = QpController(DEFAULT_MODEL, StandTask(), ClfQpConfig(torque_limit=30.0))
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, stance_state)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    sol = controller.solve_for(context)
    assert sol.ok
    assert np.abs(sol.result.x).max() > 0.0  # a start of zeros would pass unchanged
    np.testing.assert_array_equal(controller.output_value(values, "warm_start"), sol.result.x)


def test_a_singular_kkt_system_on_the_fused_path_takes_the_least_squares_dynamics(
    robot, stance_state
):
    """ClfQp.assemble with the output CLF alone (compiled.clf_assemble): a singular KKT system
    (both soles' contact rows the same: dependent) falls back to the least-squares solution of
    eq. (34), as _KktWorkspace.solve does, not to the unsolved array."""
    cfg = ClfQpConfig()
    qp = ClfQp(cfg, robot.B, {BOTH: 3}, torque_limits=robot.torque_limits(80.0))
    assert len(qp.terms) == 1  # the fused path
    snap = robot.evaluate(stance_state)  # a snapshot of its own: its rows may be edited
    snap.J_soles[3:] = snap.J_soles[:3]  # the right sole's rows are the left's
    snap.Jdot_v_soles[3:] = snap.Jdot_v_soles[:3]
    builder = OutputBuilder(robot, snap).com_x((snap.com[0] + 0.01, 0.0, 0.0))
    builder.com_z((snap.com[1] - 0.005, 0.0, 0.0))
    outputs = builder.torso_pitch((snap.torso_pitch, 0.0, 0.0)).build()
    blocks = qp.assemble(snap, ClfProblem(BOTH, outputs))
    nv, nu, J = robot.nv, robot.B.shape[1], snap.J_soles
    kkt = np.block([[snap.M, -J.T], [J, np.zeros((6, 6))]])
    rhs = np.zeros((nv + 6, nu + 1))
    rhs[:nv, :nu], rhs[:nv, nu] = robot.B, -snap.bias
    rhs[nv:, nu] = -(snap.Jdot_v_soles + cfg.contact_damping * (J @ snap.v))
    assert np.linalg.matrix_rank(kkt) < nv + 6
    want = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    np.testing.assert_allclose(blocks.dynamics.V, want[:nv], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(blocks.dynamics.F, want[nv:], rtol=1e-9, atol=1e-9)
    assert np.isfinite(blocks.H).all()


HUMAN_MODEL = "package://drake_biped/amber3_human.urdf"


@pytest.fixture(scope="module")
def human():
    gait = load_task_gait(HumanWalking(), HUMAN_MODEL)
    task = HumanWalkingTask(gait, HumanSwitching())
    return gait, task, QpController(HUMAN_MODEL, task, ClfQpConfig(min_normal_force=20.0))


def test_the_human_task_sees_no_touchdown_without_a_foot_wrench(human):
    """Late in the step, the swing sole lifted since the last switch: with a measured load on
    the swing sole the stance switches (test_human_walking); with no foot wrench connected,
    nothing is measured and the stance stays."""
    gait, task, controller = human
    s = task.human.surface_state(0.95 * gait.step_time, gait.v_hip, "left", gait.params)
    context = controller.CreateDefaultContext()
    context.SetTime(1.0)
    controller.set_memory(context, {"swing_lifted": 1.0, "touchdown_time": 0.5})
    controller.GetInputPort("robot_state").FixValue(context, np.concatenate([s.q, s.v]))
    memory = controller.memory(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert memory["stance"] == LEGS.index("left") and memory["steps"] == 0
    wrench = np.zeros(3 * len(LEGS))
    wrench[1], wrench[4] = 700.0, 100.0  # the stance sole's load, a landed swing sole's
    controller.GetInputPort("foot_wrench").FixValue(context, wrench)
    memory = controller.memory(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert memory["stance"] == LEGS.index("right") and memory["steps"] == 1


def test_the_run_monitor_reads_the_step_count_at_its_own_entry(human):
    """RunMonitor reads the task's step count (step_output: walking_state's "steps") in the
    controller's one state group, at that entry (tests/test_run_monitor.py's stand-in state
    answers the count at any entry)."""
    _, _, controller = human
    part = types.SimpleNamespace
    plant = part(
        GetJointByName=lambda name: part(position_start=lambda: 0),
        GetPositionNames=lambda add_model_instance_prefix: ["base_qx", "base_z", "base_qz"],
        num_discrete_state_groups=lambda: 0,
    )
    parts = {"foot_wrench_sensor": part(GetOutputPort=lambda name: None), "push_injector": None}
    built = part(
        plant=plant,
        diagram=part(GetSubsystemByName=parts.get),
        controller=controller,
        scenario=load_scenario(Path(__file__).parents[1] / "diagrams" / "nominal_clf_qp.yaml"),
    )
    rules = PushRules(step=1, touchdowns=100, min_step_time=0.25, stall_time=math.inf)
    monitor = RunMonitor(built, push=rules)
    context = controller.CreateDefaultContext()
    walking = np.zeros(len(WALKING_STATE))
    walking[WALKING_STATE.index("steps")] = 3.0
    walking[WALKING_STATE.index("tau")] = 0.2
    context.get_mutable_discrete_state_vector().get_mutable_value()[
        controller.block("walking_state")
    ] = walking
    monitor._controller_context = context
    assert monitor._steps_counted() == 3
