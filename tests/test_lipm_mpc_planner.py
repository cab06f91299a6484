"""The LipmMpcPlanner LeafSystem: ports, FixValue + Eval, re-plan cadence, failures, no NaN."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm import lipm_state_at
from drake_biped.planning.lipm_mpc import LipmMpc, MpcConfig
from drake_biped.systems.lipm_mpc_planner import (
    LipmMpcPlanner,
    plan_com_reference,
    plan_output,
    plan_size,
    reference_outputs,
)
from drake_biped.systems.plan_log import PlanLog

Z0 = 0.8
N = 30


@pytest.fixture(scope="module")
def mpc() -> LipmMpc:
    return LipmMpc(MpcConfig(com_height=Z0, solver="osqp"), GaitSchedule(GaitConfig()))


def _initialized(planner, com, t=0.0):
    context = planner.CreateDefaultContext()
    context.SetTime(t)
    planner.GetInputPort("com_state").FixValue(context, com)
    planner.ExecuteInitializationEvents(context)
    return context


def test_ports(mpc):
    planner = LipmMpcPlanner(mpc)
    assert planner.num_input_ports() == 1
    assert planner.GetInputPort("com_state").size() == 2
    sizes = {"com_reference": 3, "zmp_reference": 3, "num_failures": 1, "references": 6}
    sizes |= {"t_plan": 1, "plan_samples": 3 * (N + 1), "plan_inputs": N}
    assert {
        planner.get_output_port(i).get_name() for i in range(planner.num_output_ports())
    } == set(sizes)
    for name, size in sizes.items():
        assert planner.GetOutputPort(name).size() == size
    # Outputs follow state and time only: no algebraic loop through the robot.
    assert not planner.HasAnyDirectFeedthrough()


def test_fix_value_and_eval(mpc):
    planner = LipmMpcPlanner(mpc)
    com = np.array([0.01, 0.0])
    context = _initialized(planner, com)
    # At t = 0 the plan starts from the input and a ZMP under the COM (the LIPM at rest):
    # x_c = 0.01, xdot_c = 0, xddot_c = omega^2 (x_c - x_z) = 0.
    np.testing.assert_allclose(planner.GetOutputPort("com_reference").Eval(context), [0.01, 0, 0])
    # ZMP 0.01, inside the side-by-side support [-0.05, 0.15].
    np.testing.assert_allclose(
        planner.GetOutputPort("zmp_reference").Eval(context), [0.01, -0.05, 0.15]
    )
    samples = planner.plan_samples(context)
    assert samples.shape == (N + 1, 3) and planner.plan_start_time(context) == 0.0
    np.testing.assert_allclose(samples[0], [0.01, 0.0, 0.01])
    assert planner.GetOutputPort("num_failures").Eval(context)[0] == 0

    # The same plan from the plain API; between samples the outputs follow the exact LIPM.
    plan = mpc.plan(0.0, np.array([0.01, 0.0, 0.01]))
    np.testing.assert_allclose(samples, plan.X, atol=1e-6)
    context.SetTime(0.137)  # no event: the stored plan, read later
    xc, vc, xz = lipm_state_at(plan.X[1], plan.U[1], 0.037, mpc.config.omega)
    np.testing.assert_allclose(
        planner.GetOutputPort("com_reference").Eval(context),
        [xc, vc, mpc.config.omega**2 * (xc - xz)],
        atol=1e-6,
    )


def _count_reference_calls(monkeypatch) -> list[float]:
    """The times at which LipmMpcPlanner computes its `references` output, while patched."""
    calls = []
    calc = LipmMpcPlanner._calc_references

    def counted(self, context, output):
        calls.append(context.get_time())
        calc(self, context, output)

    monkeypatch.setattr(LipmMpcPlanner, "_calc_references", counted)
    return calls


def test_reference_outputs_split_the_one_python_output_in_cpp(mpc, monkeypatch):
    """In a diagram the references come from `references` through a C++ Demultiplexer: the
    same values as the planner's own two ports, and one Python output evaluated per time."""
    calls = _count_reference_calls(monkeypatch)
    builder = DiagramBuilder()
    planner = builder.AddNamedSystem("planner", LipmMpcPlanner(mpc))
    ports = reference_outputs(builder, planner)
    for name, port in ports.items():
        assert not isinstance(port.get_system(), LipmMpcPlanner), name
        builder.ExportOutput(port, name)
    builder.ExportInput(planner.GetInputPort("com_state"), "com_state")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("com_state").FixValue(context, [0.01, 0.02])
    diagram.ExecuteInitializationEvents(context)
    own = planner.GetMyContextFromRoot(context)
    for t in (0.0, 0.137, 0.25):
        context.SetTime(t)
        calls.clear()
        for name in ports:
            value = diagram.GetOutputPort(name).Eval(context)
            np.testing.assert_array_equal(value, planner.GetOutputPort(name).Eval(own))
        assert calls == [t]  # both references, the diagram's and the planner's: one call


def test_the_plan_output_gives_com_reference_to_the_bit_with_no_python_call(mpc, monkeypatch):
    """plan_output is the planner's state through C++ (no Python output evaluated), and
    plan_com_reference on it equals com_reference to the bit: before the plan's start, between
    its samples, on them, past its horizon, and after re-plans (a simulated planner)."""
    calls = _count_reference_calls(monkeypatch)
    builder = DiagramBuilder()
    planner = builder.AddNamedSystem("planner", LipmMpcPlanner(mpc, replan_period=0.05))
    port = plan_output(builder, planner)
    assert not isinstance(port.get_system(), LipmMpcPlanner) and port.size() == plan_size(N)
    builder.ExportOutput(port, "plan")
    builder.ExportInput(planner.GetInputPort("com_state"), "com_state")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("com_state").FixValue(context, [0.01, 0.05])
    simulator.Initialize()
    cfg = mpc.config
    for t_sim in (0.0, 0.12, 0.31):
        simulator.AdvanceTo(t_sim)
        t_plan = planner.plan_start_time(planner.GetMyContextFromRoot(simulator.get_context()))
        assert t_plan == pytest.approx(int(t_sim / 0.05) * 0.05)  # re-planned
        for dt in (-0.01, 0.0, 0.0371, 0.1, 0.2501, 1.3, 2.95, 3.0, 3.7):
            context = simulator.get_context().Clone()  # (at another time)
            own = planner.GetMyContextFromRoot(context)
            context.SetTime(t_plan + dt)
            calls.clear()
            plan = diagram.GetOutputPort("plan").Eval(context)
            assert calls == []  # no Python output evaluated
            got = plan_com_reference(plan, context.get_time(), N, cfg.dt, cfg.omega)
            want = planner.GetOutputPort("com_reference").Eval(own)
            assert got == want.tolist(), dt  # every bit


@pytest.mark.parametrize("t_final", [0.2555, 0.25])  # between re-plans, on one
def test_the_plan_log_gives_the_references_a_logger_reads_each_tick_to_the_bit(mpc, t_final):
    """The references after the run from the plan logged at the re-plans (plan_log.PlanLog)
    against a logger of the references output each tick: at each re-plan time (3 x 0.05 s a
    rounding error past 150 x 0.001 s) the logger reads the plan before the re-plan, at t = 0
    the initialization's, past the last logged re-plan the one the run ends with."""
    builder = DiagramBuilder()
    planner = builder.AddNamedSystem("planner", LipmMpcPlanner(mpc, replan_period=0.05))
    com = builder.AddSystem(ConstantVectorSource([0.0, 0.02]))  # the plans jump at re-plans
    builder.Connect(com.get_output_port(), planner.GetInputPort("com_state"))
    in_loop = LogVectorOutput(planner.GetOutputPort("references"), builder, 0.001)
    plan_log = PlanLog(planner, plan_output(builder, planner))
    logs = {
        name: plan_log.logger(builder, name, in_loop) for name in ("com_reference", "zmp_reference")
    }
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(t_final)
    context = simulator.get_context()
    want = in_loop.FindLog(context)
    assert want.num_samples() == int(t_final / 0.001) + 1
    assert plan_log.sink.FindLog(context).num_samples() == 6  # t = 0, 0.05, ..., 0.25
    for name, rows in (("com_reference", slice(0, 3)), ("zmp_reference", slice(3, 6))):
        got = logs[name].FindLog(context)
        np.testing.assert_array_equal(got.sample_times(), want.sample_times())
        np.testing.assert_array_equal(got.data(), want.data()[rows], err_msg=name)
    jumps = np.abs(np.diff(want.data()[0])) > 1e-4  # the re-plans show in the COM reference
    assert jumps.sum() >= 4


@pytest.mark.parametrize(
    "period, t_final, plans, t_last", [(None, 1.05, 12, 1.0), (0.01, 0.205, 22, 0.2)]
)
def test_simulated_replan_cadence_and_no_nan(mpc, period, t_final, plans, t_last):
    planner = LipmMpcPlanner(mpc, replan_period=period)
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    planner.GetInputPort("com_state").FixValue(context, [0.0, 0.02])
    simulator.Initialize()
    assert planner.num_plans(context) == 1
    seen = []
    for t in np.linspace(0.0, t_final, 12)[1:]:
        simulator.AdvanceTo(t)
        for name in ("com_reference", "zmp_reference"):
            value = planner.GetOutputPort(name).Eval(context)
            assert np.all(np.isfinite(value)), name
        seen.append(planner.plan_start_time(context))
    # The initialization, then one per period on the grid from t = 0 (which repeats it).
    assert planner.num_plans(context) == plans
    assert planner.plan_start_time(context) == pytest.approx(t_last)
    assert np.all(np.diff(seen) >= 0)
    assert planner.GetOutputPort("num_failures").Eval(context)[0] == 0


def test_infeasible_plans_are_counted_and_the_outputs_stay_finite(mpc):
    planner = LipmMpcPlanner(mpc)
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    # At x = 0 with 2 m/s: the capture point is 57 cm ahead, beyond the 15 cm toe.
    planner.GetInputPort("com_state").FixValue(context, [0.0, 2.0])
    simulator.AdvanceTo(0.35)
    # The initialization, then t = 0 (again), 0.1, 0.2, 0.3.
    assert planner.GetOutputPort("num_failures").Eval(context)[0] == 5
    assert planner.num_plans(context) == 0
    for name in ("com_reference", "zmp_reference"):
        assert np.all(np.isfinite(planner.GetOutputPort(name).Eval(context)))
    # It plans again as soon as the COM can be caught; the failures stay counted.
    planner.GetInputPort("com_state").FixValue(context, [0.0, 0.0])
    simulator.AdvanceTo(0.45)
    assert planner.num_plans(context) == 1
    assert planner.plan_start_time(context) == pytest.approx(0.4)
    assert planner.GetOutputPort("num_failures").Eval(context)[0] == 5


def test_constructor_validation(mpc):
    with pytest.raises(ValueError, match="replan_period"):
        LipmMpcPlanner(mpc, replan_period=0.0)
    with pytest.raises(ValueError, match="initial_zmp"):
        LipmMpcPlanner(mpc, initial_zmp=float("nan"))


def test_a_non_finite_com_is_a_counted_failure(mpc):
    """A blown-up robot (NaN COM) keeps the last plan and counts; nothing raises."""
    planner = LipmMpcPlanner(mpc)
    context = _initialized(planner, np.array([0.01, 0.0]))
    before = planner.plan_samples(context)
    planner.GetInputPort("com_state").FixValue(context, [np.nan, 0.0])
    context.SetDiscreteState(planner.EvalUniquePeriodicDiscreteUpdate(context))
    assert planner.GetOutputPort("num_failures").Eval(context)[0] == 1
    np.testing.assert_array_equal(planner.plan_samples(context), before)


def test_replans_start_from_the_plans_own_zmp_not_the_com(mpc):
    """The chapter's third change: a re-plan takes the COM position and velocity measured now
    and the ZMP of the running plan (no ZMP feedback), never the COM as the ZMP."""
    planner = LipmMpcPlanner(mpc)
    context = planner.CreateDefaultContext()
    planner.GetInputPort("com_state").FixValue(context, np.array([0.03, 0.05]))
    simulator = Simulator(planner, context)
    simulator.Initialize()  # the first plan starts with the ZMP under the COM
    first = planner.plan_samples(context)
    simulator.AdvanceTo(0.15)
    samples = planner.plan_samples(context)
    assert planner.plan_start_time(context) == pytest.approx(0.1)
    np.testing.assert_allclose(samples[0, :2], [0.03, 0.05])
    assert samples[0, 2] == pytest.approx(first[1, 2], abs=1e-9)  # the plan's ZMP at 0.1 s
    assert abs(samples[0, 2] - 0.03) > 1e-3
