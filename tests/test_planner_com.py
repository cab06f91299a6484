"""The separate planner re-plans from the COM a robot has: the controller's model at the state
the controller reads (with a model error and a sensor fault, the wrong model at the faulty
reading), never the plant's true COM; with no fault that is the plant's COM to the bit."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.fault_injection import controller_robot
from drake_biped.plant import make_control_plant
from drake_biped.scenario import Faults, load_scenario
from drake_biped.systems.com_sensor import com_state, com_states


def _advanced(scenario, t: float):
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(t)
    return built, context


def _port(built, system: str, port: str, context) -> np.ndarray:
    sub = built.diagram.GetSubsystemByName(system)
    sub_context = sub.GetMyContextFromRoot(context)
    if sub.HasInputPort(port):
        return sub.GetInputPort(port).Eval(sub_context).copy()
    return sub.GetOutputPort(port).Eval(sub_context).copy()


@pytest.fixture(scope="module")
def zmp_walk():
    return load_scenario(DIAGRAMS / "zmp_walking.yaml")


def test_under_a_model_error_and_noise_the_planner_is_fed_the_model_s_com_of_the_reading(
    zmp_walk,
):
    faults = Faults(com_offset_x=1e-3, velocity_noise=0.05)
    built, context = _advanced(dataclasses.replace(zmp_walk, faults=faults), 0.01)
    fed = _port(built, "planner", "com_state", context)
    measured = _port(built, "sensor_faults", "measured_state", context)
    true_state = built.plant.GetPositionsAndVelocities(built.plant.GetMyContextFromRoot(context))
    model = controller_robot(zmp_walk.model, faults)
    x, _, xdot, _ = com_state(model.plant, model.context.Clone(), measured)
    np.testing.assert_array_equal(fed, [x, xdot])
    # Not the plant's COM, of either state: the offset moves x, the noise xdot.
    plant_context = built.plant.CreateDefaultContext()
    true_x, _, true_xdot, _ = com_state(built.plant, plant_context, true_state)
    reading_x, _, reading_xdot, _ = com_state(built.plant, plant_context, measured)
    assert x - reading_x > 0.5e-3  # the model's COM sits ahead of the plant's
    assert abs(xdot - true_xdot) > 1e-4 and x != true_x


def test_a_nan_reading_at_a_re_plan_is_a_failed_re_plan_not_a_crash(zmp_walk):
    period = zmp_walk.task.planner.replan_period
    faults = Faults(nan_times=[period])
    built, context = _advanced(dataclasses.replace(zmp_walk, faults=faults), 1.5 * period)
    assert np.isnan(_port(built, "com_sensor", "com", context)).sum() == 0  # a finite tick now
    assert _port(built, "planner", "num_failures", context)[0] == 1


def test_a_nan_first_reading_leaves_a_finite_plan_and_the_walk_goes_on(zmp_walk):
    """The fault NaNs a joint velocity on the very first tick: the planner's held plan and first
    plan start from the COM position it still reads, at rest; the re-plan of that tick fails
    (counted), the next one plans, and the controller keeps ticking."""
    period = zmp_walk.task.planner.replan_period
    faults = Faults(nan_times=[0.0])
    built, context = _advanced(dataclasses.replace(zmp_walk, faults=faults), 1.5 * period)
    assert np.isfinite(_port(built, "com_sensor", "com", context)).all()
    planner = built.diagram.GetSubsystemByName("planner").GetMyContextFromRoot(context)
    for i in range(planner.num_discrete_state_groups()):
        assert np.isfinite(planner.get_discrete_state(i).value()).all()
    assert np.isfinite(_port(built, "planner", "com_reference", context)).all()
    assert _port(built, "planner", "num_failures", context)[0] == 1
    assert built.planner.num_plans(planner) == 2  # the initialization's and the next re-plan's


def test_with_no_fault_the_planner_s_com_is_the_plant_s_to_the_bit(zmp_walk):
    built, context = _advanced(zmp_walk, 0.01)
    fed = _port(built, "planner", "com_state", context)
    state = built.plant.GetPositionsAndVelocities(built.plant.GetMyContextFromRoot(context))
    x, _, xdot, _ = com_state(built.plant, built.plant.CreateDefaultContext(), state)
    np.testing.assert_array_equal(fed, [x, xdot])
    assert xdot != 0.0


@pytest.mark.parametrize("stem", ["zmp_walking", "human_walking"])
def test_the_controller_s_model_and_the_plant_give_the_same_com_bits(stem):
    """The record's COM (the plant's, from the state log) and the sensor's (the controller's
    model parsed from the same file) agree to the bit on random states."""
    built = build_diagram(load_scenario(DIAGRAMS / f"{stem}.yaml"))
    n = built.plant.num_positions() + built.plant.num_velocities()
    states = np.random.default_rng(0).normal(size=(200, n))
    control = make_control_plant(built.scenario.model)
    np.testing.assert_array_equal(com_states(built.plant, states), com_states(control, states))
