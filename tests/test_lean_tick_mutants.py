"""Behaviour of the lean tick that the QP reference ticks do not reach (found by mutation testing
of 95023ef, bf127f3, d5191dc): the human-inspired targets held past the step time, and the warm
start written after a good solve only."""

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.human_inspired.cwf import cwf, cwf_dot
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.human_walking import (
    HumanSwitching,
    HumanWalking,
    HumanWalkingTask,
    load_task_gait,
)
from drake_biped.tasks.stand import StandTask

HUMAN_MODEL = "package://drake_biped/amber3_human.urdf"


@pytest.fixture(scope="module")
def human():
    gait = load_task_gait(HumanWalking(), HUMAN_MODEL)
    controller = QpController(
        HUMAN_MODEL, HumanWalkingTask(gait, HumanSwitching()), ClfQpConfig(min_normal_force=20.0)
    )
    return gait, controller.task


def _stack_at(gait, task, fraction):
    """The task's outputs (left stance) on the surface at tau = fraction x step time."""
    s = task.human.surface_state(fraction * gait.step_time, gait.v_hip, "left", gait.params)
    snap = task.robot.evaluate(np.concatenate([s.q, s.v]))
    phase = task.phase(snap, "left")
    return snap, phase, task.stack(snap, "left", phase)


def test_within_the_step_the_targets_follow_the_phase(human):
    gait, task = human
    snap, phase, stack = _stack_at(gait, task, 0.5)
    assert 0.0 < phase.tau < gait.step_time
    alpha = gait.params.alpha
    np.testing.assert_allclose(stack.y_d[1:], cwf(alpha, phase.tau), rtol=0, atol=1e-12)
    C2 = task.human.actual_rows("left")
    dy = cwf_dot(alpha, phase.tau)
    np.testing.assert_allclose(stack.J[1:], C2 - np.outer(dy, phase.J), rtol=0, atol=1e-12)


def test_past_the_step_time_the_targets_hold_their_guard_values(human):
    gait, task = human
    snap, phase, stack = _stack_at(gait, task, 1.2)
    T = gait.step_time
    assert phase.tau > T  # a late step (e.g. after a push)
    assert stack.names[1:] == list(task.tracked[1:])
    np.testing.assert_allclose(stack.y_d[1:], cwf(gait.params.alpha, T), rtol=0, atol=1e-12)
    assert not np.allclose(stack.y_d[1:], cwf(gait.params.alpha, phase.tau), atol=1e-6)
    # Held targets have no rate: the outputs' Jacobian is the plain C2 and their bias zero.
    np.testing.assert_array_equal(stack.J[1:], task.human.actual_rows("left"))
    np.testing.assert_array_equal(stack.bias[1:], 0.0)


def _stand(**kwargs):
    return QpController(DEFAULT_MODEL, StandTask(), ClfQpConfig(torque_limit=30.0, **kwargs))


def _num_vars(controller) -> int:
    return controller.output_value(controller.CreateDefaultContext(), "warm_start").size


def _tick(controller, state, warm):
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, state)
    x = context.get_mutable_discrete_state_vector().get_mutable_value()  # its one group
    x[controller.block("warm_start")] = warm  # (checked next)
    assert np.array_equal(controller.output_value(context, "warm_start"), warm)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    return context, values


def test_a_good_solve_is_the_next_ticks_warm_start(stance_state):
    controller = _stand()
    warm = np.full(_num_vars(controller), 0.5)
    context, values = _tick(controller, stance_state, warm)
    sol = controller.solve_for(context)  # the same QP from the same warm start
    assert sol.ok
    assert not np.allclose(sol.result.x, warm)
    np.testing.assert_array_equal(controller.output_value(values, "warm_start"), sol.result.x)


def test_a_failed_solve_keeps_the_last_warm_start(stance_state):
    # 1000 N under each foot cannot be pushed with 30 N m joints: the QP is infeasible.
    controller = _stand(min_normal_force=1000.0)
    warm = np.full(_num_vars(controller), 0.5)
    context, values = _tick(controller, stance_state, warm)
    assert not controller.solve_for(context).ok
    np.testing.assert_array_equal(controller.output_value(values, "warm_start"), warm)


def test_daqps_kept_scaling_leaves_a_column_without_curvature_as_it_is():
    """A zero or negative Hessian diagonal entry (a variable with no quadratic cost) and a zero
    row: the in-place scaling is equilibrate's, with d = 1 on those columns, all finite."""
    from drake_biped.control.qp import _Equilibrator, equilibrate

    rng = np.random.default_rng(7)
    n, m = 5, 4
    L = rng.normal(size=(n, n))
    H = L @ L.T
    H[1, :] = H[:, 1] = 0.0
    H[3, 3] = -0.5
    f, A = rng.normal(size=n), rng.normal(size=(m, n))
    A[2] = 0.0
    lb, ub = -rng.uniform(1, 2, size=m), rng.uniform(1, 2, size=m)
    want = equilibrate(H, f, A, lb, ub)
    with np.errstate(invalid="ignore"):  # its sqrt of the negative entry (NaN, then d = 1)
        got = _Equilibrator(n, m)(H, f, A, lb, ub)
    for g, w in zip(got, want, strict=True):
        assert np.all(np.isfinite(g))
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(got[-1][[1, 3]], 1.0)
