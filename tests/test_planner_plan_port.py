"""The ZMP walk's tick reads the planner's plan (C++ state outputs, no Python call a step) when
no logger reads the references each tick, and com_reference (the Python output the loggers
evaluate anyway) when one does: both wirings walk to the same bits."""

import dataclasses

import numpy as np
import pytest
from conftest import log_signals
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_biped.analysis.records import collect_log
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import AtTime, LoggingConfig, PushConfig, load_scenario

RECORD = ["state", "actuation", "diagnostics", "foot_wrench", "other_contacts"]
CLOCK = [DIAGNOSTICS.index(name) for name in ("qp_solve_time", "tick_time")]  # wall clock


def _walk(scenario, seconds=0.45):
    built = build_diagram(dataclasses.replace(scenario, duration=seconds))
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(seconds)  # past four re-plans (0.1 s)
    controller = built.controller.GetMyContextFromRoot(context)
    wired = {
        name: built.controller.GetInputPort(name).HasValue(controller)
        for name in ("plan", "com_reference")
    }
    logs = {name: built.loggers[name].FindLog(context).data().copy() for name in RECORD}
    logs["diagnostics"] = np.delete(logs["diagnostics"], CLOCK, axis=0)
    return wired, logs


@pytest.fixture(scope="module")
def zmp_walk():
    return load_scenario(DIAGRAMS / "zmp_walking.yaml")


def test_the_plan_wiring_walks_the_same_bits_as_the_shared_references(zmp_walk):
    shared, shared_logs = _walk(zmp_walk)  # every signal logged each tick: the default
    assert shared == {"plan": False, "com_reference": True}
    unlogged = dataclasses.replace(zmp_walk, logging=LoggingConfig(RECORD))
    planned, planned_logs = _walk(unlogged)
    assert planned == {"plan": True, "com_reference": False}
    for name in RECORD:
        np.testing.assert_array_equal(planned_logs[name], shared_logs[name], err_msg=name)
    # A longer logging period reads the references less often than each tick: the plan too.
    sparse = LoggingConfig(None, 10 * zmp_walk.controller.period)
    assert _walk(dataclasses.replace(zmp_walk, logging=sparse), 0.05)[0]["plan"]


@pytest.mark.slow
def test_the_pushed_walk_logs_the_same_bits_on_the_plan(zmp_walk):
    """The pushed ZMP walk of tests/test_loop_identity.py, 2.5 s, on both wirings: every
    logged signal but the references equal to the bit (push force included)."""
    pushed = dataclasses.replace(zmp_walk, push=PushConfig(60.0, AtTime(1.5), 0.1), duration=2.5)
    unlogged = LoggingConfig([*RECORD, "output_tracking", "mpc_failures", "push_force"])
    shared = log_signals(_run(pushed)[1])
    planned_wired, planned = _run(dataclasses.replace(pushed, logging=unlogged))
    planned = log_signals(planned)
    assert planned_wired and np.max(planned["push_force"]) == 60.0
    assert planned.keys() <= shared.keys()
    for name in planned:
        np.testing.assert_array_equal(planned[name], shared[name], err_msg=name)


def _run(scenario):
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(scenario.duration)
    wired = built.controller.GetInputPort("plan").HasValue(
        built.controller.GetMyContextFromRoot(context)
    )
    tracked = built.controller.task.tracked
    return wired, collect_log(built.loggers, context, built.plant, scenario.model, tracked)
