"""Tests aimed at the survivors of the session3 mutation set (tests/mutation/mutants.py,
docs/mutation.md): this session's new code (the plan log, ParametricQp's trimmed
MathematicalProgram path, the tick's bookkeeping in one compiled call each)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_biped.control import tick_kernels
from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.control.controller_io import AT_LIMIT, DIAG, DIAGNOSTICS, RELAXED
from drake_biped.control.qp import ParametricQp
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc import LipmMpc
from drake_biped.planning.lipm_mpc_problem import MpcConfig
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.systems.lipm_mpc_planner import LipmMpcPlanner, plan_output
from drake_biped.systems.plan_log import PlanLog
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.stand import StandTask


# ---- plan_log: a rerun of the same diagram (a sweep's reset) ---------------------------------
def test_the_plan_log_after_a_reset_gives_the_second_run_s_references():
    """A sweep reruns one diagram: default context, t = 0, every logger's FindMutableLog
    cleared. The stand-ins' references must then be the second run's (the same sample times,
    another COM): the plan log emptied by the reset, the cache not the first run's."""
    mpc = LipmMpc(MpcConfig(com_height=0.8, solver="osqp"), GaitSchedule(GaitConfig()))
    builder = DiagramBuilder()
    planner = builder.AddNamedSystem("planner", LipmMpcPlanner(mpc, replan_period=0.05))
    com = builder.AddSystem(ConstantVectorSource([0.0, 0.02]))
    builder.Connect(com.get_output_port(), planner.GetInputPort("com_state"))
    in_loop = LogVectorOutput(planner.GetOutputPort("references"), builder, 0.001)
    plan_log = PlanLog(planner, plan_output(builder, planner))
    logs = {name: plan_log.logger(builder, name, in_loop) for name in ("com_reference",)}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    runs = []
    for velocity in (0.02, -0.03):
        diagram.SetDefaultContext(context)
        context.SetTime(0.0)
        com.get_mutable_source_value(com.GetMyMutableContextFromRoot(context)).SetFromVector(
            [0.0, velocity]
        )
        for logger in (in_loop, *logs.values()):
            logger.FindMutableLog(context).Clear()
        simulator.Initialize()
        simulator.AdvanceTo(0.12)
        want = in_loop.FindLog(context)
        got = logs["com_reference"].FindLog(context)
        np.testing.assert_array_equal(got.sample_times(), want.sample_times())
        np.testing.assert_array_equal(got.data(), want.data()[:3])
        assert plan_log.sink.FindLog(context).num_samples() == 3  # t = 0, 0.05, 0.1
        runs.append(got.data())
    assert np.abs(runs[0] - runs[1]).max() > 1e-3  # the two runs differ


def test_the_references_bounds_are_the_schedule_s_at_their_own_time():
    """references_at's lo, hi: the walk's ZMP bounds at t, not at the plan's start (they change
    at the phases' edges while one plan is held)."""
    schedule = GaitSchedule(GaitConfig())
    mpc = LipmMpc(MpcConfig(com_height=0.8, solver="osqp"), schedule)
    planner = LipmMpcPlanner(mpc, replan_period=0.05)
    n = mpc.config.horizon_steps
    plan = (0.0, [[0.0, 0.0, 0.0]] * (n + 1), [0.0] * n)
    times = [0.5, 3.5, 4.5, 6.5]
    bounds = [planner.references_at(t, plan)[4:] for t in times]
    assert bounds == [list(schedule.zmp_bounds(t)) for t in times]
    assert len({tuple(b) for b in bounds}) == len(times)  # each phase its own


# ---- ParametricQp's MathematicalProgram path -------------------------------------------------
def _random_qp(rng, n=3, m=4, n_eq=1):
    L = rng.standard_normal((n, n))
    H, f = L @ L.T + np.eye(n), rng.standard_normal(n)
    A = rng.standard_normal((m, n))
    lb, ub = np.full(m, -1.0), np.full(m, 1.0)
    A_eq, b_eq = rng.standard_normal((n_eq, n)), rng.standard_normal(n_eq)
    return H, f, A, lb, ub, A_eq, b_eq


@pytest.mark.parametrize("solver", ["osqp", "clarabel"])
@pytest.mark.parametrize("scale", [False, True])
def test_with_equalities_each_update_is_solved_as_by_a_new_program(solver, scale):
    """The equality rows' binding reaches every update (the direct path is for programs
    without equalities only): each solution meets that update's A_eq x = b_eq."""
    rng = np.random.default_rng(5)
    kept = ParametricQp(3, 4, 1, solver, fallback=None, scale=scale)
    for _ in range(3):
        data = _random_qp(rng)
        kept.update(*data)
        fresh = ParametricQp(3, 4, 1, solver, fallback=None, scale=scale)
        fresh.update(*data)
        got, want = kept.solve(), fresh.solve()
        assert got.ok and want.ok
        np.testing.assert_allclose(got.x, want.x, atol=1e-5)
        np.testing.assert_allclose(data[5] @ got.x, data[6], atol=1e-5)


def _infeasible(qp):
    """x_0 >= 1 and x_0 <= -1."""
    A = np.array([[1.0, 0.0], [1.0, 0.0]])
    qp.update(np.eye(2), np.zeros(2), A, np.array([1.0, -np.inf]), np.array([np.inf, -1.0]))


def _feasible(qp):
    A = np.array([[1.0, 1.0], [1.0, -1.0]])
    qp.update(np.eye(2), np.array([-1.0, 0.5]), A, np.array([-0.3, -1.0]), np.array([0.3, 1.0]))


@pytest.mark.parametrize("solver", ["osqp", "clarabel"])
def test_a_failed_solve_reports_its_status_and_keeps_the_last_good_warm_start(solver):
    """An infeasible program: not ok, not kSolutionFound, the solver's own status; the next
    solve without a guess starts from the last good solution (as a program given it does)."""
    qp = ParametricQp(2, 2, 0, solver, fallback=None)
    _feasible(qp)
    good = qp.solve()
    assert good.ok and good.status == "kSolutionFound"
    assert qp.solver_status == (1 if solver == "osqp" else "Solved")  # OSQP_SOLVED
    _infeasible(qp)
    bad = qp.solve()
    assert not bad.ok and bad.status != "kSolutionFound"
    if solver == "osqp":
        assert qp.solver_status == 3  # OSQP_PRIMAL_INFEASIBLE (OSQP 1.x's codes)
    else:
        assert qp.solver_status == "PrimalInfeasible"
    _feasible(qp)
    again = qp.solve()
    other = ParametricQp(2, 2, 0, solver, fallback=None)
    _feasible(other)
    want = other.solve(good.x)
    np.testing.assert_array_equal(again.x, want.x)
    assert again.iterations == want.iterations


class _NanSuccess:
    """A MathematicalProgram solver reporting success with a non-finite x."""

    def Solve(self, prog, guess, options):  # noqa: N802
        return self

    def is_success(self):
        return True

    def get_x_val(self):
        return np.array([0.1, np.nan])

    def get_solver_details(self):
        return type("Details", (), {"status": "Solved", "iterations": 4, "solve_time": 1e-6})()


def test_a_reported_success_with_a_non_finite_x_is_a_failure():
    """ok needs every entry of x finite as well as the solver's success: such an x is not ok and
    never the next warm start."""
    qp = ParametricQp(2, 2, 0, "clarabel", fallback=None)
    _feasible(qp)
    good = qp.solve()
    qp._solver = _NanSuccess()
    bad = qp.solve()
    assert not bad.ok and bad.iterations == 4
    np.testing.assert_array_equal(qp._guess, good.x)


# ---- the tick's end: tick_kernels.finish_tick and QpController's use of it -------------------
def _finish(ok, u, delta, start=0):
    """finish_tick on a state [u (2) | warm (3) | tracking (3 x 2) | diagnostics], every entry
    first -1: (the state, its blocks)."""
    n_diag = len(DIAGNOSTICS)
    blocks = np.array([0, 2, 5, 11, 2, 3, 2, n_diag], dtype=np.int64)
    x = np.full(11 + n_diag, -1.0)
    y, y_d = np.array([0.5]), np.array([0.7])
    limits, z = np.array([10.0, 10.0]), np.array([1.0, 2.0, 3.0])
    tick_kernels.finish_tick(
        x, blocks, y, y_d, start, u, z, limits, ok, 2e-5, 0.3, delta, 1, 7, False, RELAXED,
        AT_LIMIT,
    )  # fmt: skip
    return x, x[11:]


def test_finish_tick_writes_torques_and_warm_start_only_on_a_good_solve():
    x, _ = _finish(True, np.array([1.0, -2.0]), 0.0)
    np.testing.assert_array_equal(x[:5], [1.0, -2.0, 1.0, 2.0, 3.0])
    x, diag = _finish(False, np.array([np.nan, np.nan]), 0.0)
    np.testing.assert_array_equal(x[:5], -1.0)  # the last good torques and warm start held
    assert diag[DIAG["qp_ok"]] == 0.0 and diag[DIAG["num_failures"]] == 0.0  # (-1 + 1)


def test_finish_tick_flags_a_torque_at_its_limit_only_when_relaxed():
    at_limit = np.array([10.0, 0.0])
    for delta, want in ((0.0, 0.0), (0.5 * RELAXED, 0.0), (0.1, 1.0)):
        _, diag = _finish(True, at_limit, delta)
        assert diag[DIAG["relaxed_at_torque_limit"]] == want, delta
    _, diag = _finish(True, np.array([9.0, 0.0]), 0.1)  # relaxed, no torque at its limit
    assert diag[DIAG["relaxed_at_torque_limit"]] == 0.0


@pytest.mark.parametrize("start", [0, 1, -1])
def test_finish_tick_fills_the_tracking_at_the_stack_s_start(start):
    """output_tracking [actual, desired, active] of 2 tracked outputs, the stack's one output
    at `start`; start < 0 leaves the block to the caller."""
    x, _ = _finish(True, np.zeros(2), 0.0, start)
    if start < 0:
        np.testing.assert_array_equal(x[5:11], -1.0)
        return
    want = np.zeros(6)
    want[start], want[2 + start], want[4 + start] = 0.5, 0.7, 1.0
    np.testing.assert_array_equal(x[5:11], want)


def test_a_tick_writes_its_solve_s_x_torques_and_solve_time(stance_state):
    """The tick's state after one update: actuation u, the whole warm start x and the
    diagnostics' qp_solve_time of the very solve the task made (its tick_time apart)."""
    controller = QpController(DEFAULT_MODEL, StandTask(), ClfQpConfig(torque_limit=30.0))
    solves = []
    solve = controller.task.solve

    def recorded(tick, plan, warm):
        solves.append(solve(tick, plan, warm))
        return solves[-1]

    controller.task.solve = recorded
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, stance_state)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    (sol,) = solves
    assert sol.ok
    np.testing.assert_array_equal(controller.output_value(values, "actuation"), sol.u)
    np.testing.assert_array_equal(controller.output_value(values, "warm_start"), sol.result.x)
    diag = controller.output_value(values, "diagnostics")
    assert diag[DIAG["qp_solve_time"]] == sol.result.solve_time
    assert diag[DIAG["tick_time"]] > 0.0


def test_a_stack_not_consecutive_in_tracked_is_left_to_fill_tracking():
    """QpController._fill_start: the stack's start in `tracked` where its outputs are
    consecutive there (finish_tick fills the block), else -1 (_fill_tracking scatters them)."""
    controller = QpController(DEFAULT_MODEL, StandTask(), ClfQpConfig(torque_limit=30.0))

    class Outputs:  # (a stack's names, as OutputStack has them)
        def __init__(self, names):
            self.names = names

    assert controller._fill_start(Outputs(["com_x", "com_z", "torso_pitch"])) == 0
    assert controller._fill_start(Outputs(["com_z", "torso_pitch"])) == 1
    assert controller._fill_start(Outputs(["com_x", "torso_pitch"])) == -1
