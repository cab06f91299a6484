"""The separate planner's opt-in COM velocity filter (systems/lipm_mpc_planner.ComVelocityFilter,
scenario task.planner.com_velocity_time_constant): off, the planner is as before (no state, no
event); on, each control tick takes one observer step (the LIPM's prediction from the plan's ZMP,
then the low-pass toward the reading; a NaN reading skips its part), and the re-plan starts from
the filtered velocity instead of the reading."""

import dataclasses
import math

import pytest
from pydrake.systems.analysis import Simulator

from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc import LipmMpc, MpcConfig
from drake_biped.scenario import ScenarioError, load_scenario, validate
from drake_biped.systems.lipm_mpc_planner import ComVelocityFilter, LipmMpcPlanner

DT = 0.001  # the control tick [s]


@pytest.fixture(scope="module")
def mpc() -> LipmMpc:
    return LipmMpc(MpcConfig(com_height=0.8, solver="osqp"), GaitSchedule(GaitConfig()))


def _start(planner, com0, com):
    """A simulator whose planner initialized on com0, then reads com."""
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    port = planner.GetInputPort("com_state")
    port.FixValue(context, com0)
    simulator.Initialize()
    port.FixValue(context, com)
    return simulator, context


def test_off_the_planner_declares_no_filter_state_or_event(mpc):
    off = LipmMpcPlanner(mpc)
    on = LipmMpcPlanner(mpc, velocity_filter=ComVelocityFilter(DT, 0.05))
    assert off.num_discrete_state_groups() + 1 == on.num_discrete_state_groups()
    assert off.velocity_filter is None


@pytest.mark.parametrize("predict", [True, False])
def test_each_tick_takes_one_observer_step(mpc, predict):
    tau = 0.02
    planner = LipmMpcPlanner(mpc, velocity_filter=ComVelocityFilter(DT, tau, predict))
    x, xdot0, xdot = 0.03, 0.1, 0.4
    simulator, context = _start(planner, [x, xdot0], [x, xdot])
    assert planner.com_velocity(context) == xdot0  # the first reading
    alpha, w2 = DT / (tau + DT), mpc.config.omega**2
    for k in range(1, 40):
        v = planner.com_velocity(context)
        zmp = planner.GetOutputPort("zmp_reference").Eval(context)[0]  # the plan's ZMP now
        simulator.AdvanceTo(k * DT)  # one filter update (the one at the previous tick)
        v_pred = v + (DT * w2 * (x - zmp) if predict else 0.0)
        assert planner.com_velocity(context) == pytest.approx(
            v_pred + alpha * (xdot - v_pred), rel=1e-12, abs=1e-15
        )
    assert abs(planner.com_velocity(context) - xdot0) > 0.5 * abs(xdot - xdot0)  # it moved


def test_a_nan_reading_skips_its_part_of_the_step(mpc):
    planner = LipmMpcPlanner(mpc, velocity_filter=ComVelocityFilter(DT, 0.02))
    simulator, context = _start(planner, [0.03, 0.1], [0.03, math.nan])
    v, zmp = planner.com_velocity(context), planner.GetOutputPort("zmp_reference").Eval(context)[0]
    simulator.AdvanceTo(DT)  # the prediction only
    w2 = mpc.config.omega**2
    assert planner.com_velocity(context) == pytest.approx(v + DT * w2 * (0.03 - zmp), rel=1e-12)
    planner.GetInputPort("com_state").FixValue(context, [math.nan, math.nan])
    v = planner.com_velocity(context)
    simulator.AdvanceTo(2 * DT)  # nothing
    assert planner.com_velocity(context) == v


@pytest.mark.parametrize("filtered", [False, True])
def test_the_re_plan_starts_from_the_filtered_velocity(mpc, filtered):
    # A slow filter (10 s): the estimate stays near the first reading, 0, for the first re-plan.
    velocity_filter = ComVelocityFilter(DT, 10.0, predict=False) if filtered else None
    planner = LipmMpcPlanner(mpc, replan_period=0.1, velocity_filter=velocity_filter)
    simulator, context = _start(planner, [0.03, 0.0], [0.03, 0.3])
    # 0.3 and 0.6 s: the re-plan lands a rounding error after the filter's tick (review: it
    # took the step a second time there).
    for t in (0.1, 0.2, 0.3, 0.6):
        simulator.AdvanceTo(t + DT / 2)  # the re-plan at t
        assert planner.plan_start_time(context) == pytest.approx(t)
        start = planner.plan_samples(context)[0, 1]
        if filtered:  # the estimate after the ticks 0 .. t
            assert start == pytest.approx(planner.com_velocity(context), rel=1e-12), t
            assert 0.0 < start < 0.02
        else:
            assert start == 0.3


def test_the_filter_s_periods_must_be_positive():
    for bad in (0.0, -0.01, math.inf, math.nan):
        with pytest.raises(ValueError, match="ComVelocityFilter.time_constant must be positive"):
            ComVelocityFilter(DT, bad)
        with pytest.raises(ValueError, match="ComVelocityFilter.period must be positive"):
            ComVelocityFilter(bad, 0.05)


def test_the_scenario_field_wires_the_filter_and_is_checked():
    scenario = load_scenario(DIAGRAMS / "zmp_walking.yaml")
    assert scenario.task.planner.com_velocity_time_constant is None  # off in the shipped walk
    assert build_diagram(scenario).planner.velocity_filter is None

    def with_planner(**fields):
        planner = dataclasses.replace(scenario.task.planner, **fields)
        return dataclasses.replace(
            scenario, task=dataclasses.replace(scenario.task, planner=planner)
        )

    on = validate(with_planner(com_velocity_time_constant=0.05, com_velocity_predict=False), "t")
    assert build_diagram(on).planner.velocity_filter == ComVelocityFilter(
        scenario.controller.period, 0.05, predict=False
    )
    slow = validate(with_planner(com_velocity_time_constant=0.05, com_velocity_period=0.01), "t")
    assert build_diagram(slow).planner.velocity_filter == ComVelocityFilter(0.01, 0.05)
    # The filter's own check (ComVelocityFilter.__post_init__), named by the scenario's fields.
    tau_message = r"task\.planner\.com_velocity_time_constant must be positive \[s\], got"
    period_message = r"task\.planner\.com_velocity_period must be positive \[s\], got"
    for bad in (-1.0, 0.0, math.nan):
        with pytest.raises(ScenarioError, match=tau_message):
            validate(with_planner(com_velocity_time_constant=bad), "t")
        with pytest.raises(ScenarioError, match=period_message):
            validate(with_planner(com_velocity_time_constant=0.05, com_velocity_period=bad), "t")
