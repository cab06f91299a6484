"""The human-inspired tick's compiled kernels (human_inspired/compiled.py) give the numbers of
the numpy code they replace, to rounding: the outputs of eq. (50) against the OutputBuilder's
add_rate / add_phases with CwfWithDerivatives' targets (guard values past the step time), the
centroidal momentum (eqs. 46, 53-54) and the CLF-K row (eq. 59) against their numpy formulas,
the ideal tables' point against the interpolation it replaces, the plan's one call
(plan_tick) against those pieces bit for bit; and a kernel takes arrays of any layout without
compiling for them."""

import numpy as np
import pytest

from drake_biped.control.angular_momentum import (
    AngularMomentumClf,
    AngularMomentumRegulation,
    MomentumTarget,
)
from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.outputs import OutputBuilder, Phase
from drake_biped.human_inspired import compiled
from drake_biped.human_inspired.outputs import OUTPUT_NAMES
from drake_biped.model_params import LEGS
from drake_biped.tasks.human_walking import (
    IDEAL_SAMPLES,
    HumanWalking,
    HumanWalkingTask,
    load_task_gait,
)

MODEL = "package://drake_biped/amber3_human.urdf"
REGULATION = AngularMomentumRegulation(gamma=1.0, epsilon=0.01, relaxation_weight=1e6)


def close(actual, expected, tol=1e-13):
    """Entry by entry, relative to the entry (absolute below 1), as test_tick_reference."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape
    error = np.abs(actual - expected) / np.maximum(1.0, np.abs(expected))
    assert np.max(error, initial=0.0) <= tol, np.max(error)


@pytest.fixture
def task(clf_k_task):
    return clf_k_task  # conftest's: the nominal walk's gains, REGULATION's


@pytest.fixture(scope="module")
def controller():
    """A controller of its own CLF-K task (the controller builds it)."""
    from drake_biped.systems.qp_controller import QpController

    task = HumanWalkingTask(load_task_gait(HumanWalking(), MODEL), angular_momentum=REGULATION)
    return QpController(MODEL, task, ClfQpConfig(min_normal_force=20.0))


def moving_state(task, fraction, leg, seed):
    """A surface state at `fraction` of the step, off the surface by a random velocity."""
    s = task.human.surface_state(
        fraction * task.gait.step_time, task.params.v_hip, leg, task.params
    )
    rng = np.random.default_rng(seed)
    return np.concatenate([s.q + 0.02 * rng.normal(size=s.q.size), s.v + rng.normal(size=s.v.size)])


def builder_stack(task, snap, stance, phase):
    """The numpy stack the kernel replaces (the task's code before it)."""
    h, p = task.human, task.params
    c_p, C2 = h.hip_row(stance), h.actual_rows(stance)
    if phase.tau > task.gait.step_time:
        zero = np.zeros(len(OUTPUT_NAMES))
        targets = (task._cwf(task.gait.step_time)[0], zero, zero)
    else:
        targets = task._cwf(phase.tau)
    builder = OutputBuilder(task.robot, snap)
    builder.add_rate("hip_velocity", float(c_p @ snap.v), c_p, 0.0, (p.v_hip, 0.0))
    builder.add_phases(OUTPUT_NAMES, C2 @ snap.q, C2, 0.0, phase, targets)
    return builder.build()


@pytest.mark.parametrize("leg", LEGS)
@pytest.mark.parametrize("fraction", [0.0, 0.3, 0.77, 1.2])  # 1.2: past the step, guard values
def test_the_compiled_outputs_are_the_builders(task, leg, fraction):
    snap = task.robot.evaluate(moving_state(task, fraction, leg, 1))
    phase = task.phase(snap, leg)
    assert (phase.tau > task.gait.step_time) == (fraction > 1)
    expected = builder_stack(task, snap, leg, phase)
    actual = task.stack(snap, leg, phase)
    assert actual.names == expected.names and actual.num_rd1 == expected.num_rd1 == 1
    for field in ("y", "y_d", "eta", "J", "bias"):
        close(getattr(actual, field), getattr(expected, field))


def numpy_momentum(task, snap):
    """CentroidalMomentumMatrix.evaluate's numpy arithmetic (before the kernel)."""
    M, v, mg = snap.M, snap.v, task.momentum.mg
    Cv = snap.bias[:3] + mg @ snap.J_com[:, :3]
    r_x, r_z = snap.com[0] - snap.q[0], snap.com[1] - snap.q[1]
    A_k = -M[2] - (r_z * M[0] - r_x * M[1])
    bias_k = -Cv[2] - (r_z * Cv[0] - r_x * Cv[1])
    return A_k @ v, A_k, bias_k, M[:2] @ v, Cv[:2]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_compiled_momentum_is_the_numpy_formula(task, seed):
    snap = task.robot.evaluate(moving_state(task, 0.4, "left", seed))
    k, A_k, bias_k, L, bias_l = numpy_momentum(task, snap)
    for h in (task.momentum.evaluate(snap), task.momentum.evaluate(snap, out=task._momentum)):
        close(h.k, k)
        close(h.A_k, A_k)
        close(h.bias_k, bias_k)
        close(h.L, L)
        close(h.bias_l, bias_l)
        np.testing.assert_array_equal(h.A_l, snap.M[:2])


def test_the_compiled_momentum_row_is_the_numpy_formula(task):
    snap = task.robot.evaluate(moving_state(task, 0.6, "right", 4))
    h = task.momentum.evaluate(snap)
    target = MomentumTarget(R=h.k - 0.7, R_dot=2.5, momentum=h)
    problem = ClfProblem(("right",), task.stack(snap, "right", task.phase(snap, "right")))
    problem.targets[AngularMomentumClf.slack] = target
    sol = task.qp.solve(snap, problem)
    term = task.qp.terms[1]
    row = term.row(snap, sol.dynamics, problem)
    e = h.k - target.R
    dyn = sol.dynamics
    close(row.V, e * e)
    close(row.a, 2.0 * e * (h.A_k @ dyn.V_u))
    close(row.ub, -term.rate * e * e - 2.0 * e * (h.A_k @ dyn.V_0 + h.bias_k - target.R_dot))
    assert row.slack_hessian == 2.0 * term.weight and row.slack_linear == 0.0
    # the pair form of the target: the term evaluates the momentum itself (into the same row)
    a, ub = row.a.copy(), row.ub
    row.a[:], row.ub = np.nan, np.nan
    problem.targets[AngularMomentumClf.slack] = (target.R, target.R_dot)
    pair = term.row(snap, dyn, problem)
    close(pair.a, a)
    close(pair.ub, ub)


@pytest.mark.parametrize("tau", [-0.05, 0.0, 0.1234, 0.3, 10.0])
def test_the_ideal_point_is_the_tables_interpolation(task, tau):
    leg = "left"
    snap = task.robot.evaluate(moving_state(task, 0.5, leg, 5))
    T = task.gait.step_time
    s = min(max(tau, 0.0), T) / T * (IDEAL_SAMPLES - 1)
    i = min(int(s), IDEAL_SAMPLES - 2)
    w = s - i
    R, dR = task._R[leg]
    table = task._ideal[leg]
    x = table[i] + w * (table[i + 1] - table[i])
    x[task.robot.indices.base_x] += snap.soles[leg].pose[0]
    target = task.desired_momentum(snap, leg, Phase(tau, task.phase(snap, leg).J, 0))
    tau_dot = float(task.phase(snap, leg).J @ snap.v)
    close(target.R, R[i] + w * (R[i + 1] - R[i]))
    R_dot = (dR[i] + w * (dR[i + 1] - dR[i])) * tau_dot if 0.0 <= tau <= T else 0.0
    close(target.R_dot, R_dot)
    close(task._ideal_x, x)
    close(task.ideal_state(snap, leg, tau), x)


KERNELS = (
    compiled.phase_outputs,
    compiled.ideal_point,
    compiled.centroidal_momentum,
    compiled.momentum_row,
    compiled.plan_tick,
)


def test_a_kernel_takes_any_layout_without_compiling(task):
    """Locked after `load`: F-ordered and strided arrays are converted, not compiled for."""
    snap = task.robot.evaluate(moving_state(task, 0.4, "left", 6))
    before = {d: len(d.overloads) for d in KERNELS}
    A_k, L, bias_l = np.empty(2 * snap.v.size)[::2], np.empty(2), np.empty(2)
    padded = np.zeros(2 * snap.q.size)
    padded[::2] = snap.q  # a strided q
    k, bias_k = compiled.centroidal_momentum(
        np.asfortranarray(snap.M), snap.bias, np.ascontiguousarray(snap.J_com), snap.com[0],
        snap.com[1], padded[::2], snap.v, task.momentum.mg, A_k, L, bias_l,
    )  # fmt: skip
    h = task.momentum.evaluate(snap)
    assert k == h.k and bias_k == h.bias_k
    np.testing.assert_array_equal(A_k, h.A_k)
    assert {d: len(d.overloads) for d in KERNELS} == before


def test_a_tick_writes_its_own_values_to_the_task_s_ports(controller):
    """After a controller tick, the momentum ports hold the tick's measured momentum (k, L) and
    its target (R, R_dot), walking_state and ideal_state the tick's tau, stance and surface
    state, momentum_clf the CLF-K's V_k and delta_k."""
    task = controller.task
    state = moving_state(task, 0.35, "left", 7)
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, state)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    snap = controller.robot.evaluate(state)
    phase = task.phase(snap, "left")
    h = task.momentum.evaluate(snap)
    k, L = h.k, h.L.copy()
    target = task.desired_momentum(snap, "left", phase)
    out = {name: controller.output_value(values, name) for name, _ in task.outputs}
    close(out["centroidal_momentum"], [k, *L])
    close(out["desired_momentum"], [target.R, target.R_dot])
    close(out["walking_state"], [phase.tau, LEGS.index("left"), 0.0, 0.0])
    close(out["phase"], [phase.tau])
    close(out["ideal_state"], task.ideal_state(snap, "left", phase.tau))
    assert out["momentum_clf"][0] == pytest.approx((k - target.R) ** 2, rel=1e-12)
    assert out["momentum_clf"][1] >= 0.0


@pytest.mark.parametrize("leg", LEGS)
@pytest.mark.parametrize("fraction", [0.1, 0.77, 1.2])  # 1.2: past the step, guard values
def test_the_plan_s_one_call_gives_the_pieces_numbers(controller, leg, fraction):
    """HumanWalkingTask.plan's compiled.plan_tick: its stack, momentum, target and the ports it
    writes are those of the task's separate calls (stack, momentum.evaluate, desired_momentum,
    ideal_state), bit for bit."""
    task = controller.task
    context = controller.CreateDefaultContext()
    controller.set_memory(context, {"stance": float(LEGS.index(leg))})
    state = moving_state(task, fraction, leg, 8)
    controller.get_robot_state_input_port().FixValue(context, state)
    tick = controller._prepare(context)
    plan = task.plan(tick)
    assert plan.data["stance"] == leg and not plan.data["switched"]  # no foot_wrench: no touchdown
    fields = ("y", "y_d", "eta", "J", "bias")
    planned = {f: getattr(plan.problem.outputs, f).copy() for f in fields}
    target = plan.data["momentum"]
    h = target.momentum
    measured = (h.k, h.A_k.copy(), h.bias_k, h.L.copy(), h.bias_l.copy(), target.R, target.R_dot)
    ports = {name: tick.outputs[name].copy() for name, _ in task.outputs}
    snap = controller.robot.evaluate(state)
    phase = task.phase(snap, leg)
    assert plan.data["tau"] == phase.tau
    stack = task.stack(snap, leg, phase)
    for f in fields:
        np.testing.assert_array_equal(planned[f], getattr(stack, f))
    alone = task.momentum.evaluate(snap)
    expected = task.desired_momentum(snap, leg, phase)
    for a, b in zip(
        measured,
        (alone.k, alone.A_k, alone.bias_k, alone.L, alone.bias_l, expected.R, expected.R_dot),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(h.A_l, snap.M[:2])
    np.testing.assert_array_equal(ports["phase"], [phase.tau])
    np.testing.assert_array_equal(ports["ideal_state"], task.ideal_state(snap, leg, phase.tau))
    np.testing.assert_array_equal(ports["centroidal_momentum"], [alone.k, *alone.L])
    np.testing.assert_array_equal(ports["desired_momentum"], [expected.R, expected.R_dot])
