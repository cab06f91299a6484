"""The ZMP walk's tick reads the planner's plan (C++ state outputs, no Python call a step) and
the record computes the logged references after the run from the plan logged at the re-plans
(systems/plan_log.py): every logged array equal to the bit to the wiring before, where the tick
read com_reference and a logger the references each tick (a planner without the plan's ports,
as an older version's: registry.plan_output None)."""

import dataclasses

import numpy as np
import pytest
from conftest import log_signals
from pydrake.systems.primitives import VectorLogSink
from same_run import differing_arrays

import drake_biped.tasks.registry
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.bench.loop import closed_loop_run
from drake_biped.scenario import AtTime, LoggingConfig, PushConfig, load_scenario
from drake_biped.systems.plan_log import ReferenceLog


@pytest.fixture(scope="module")
def zmp_walk():
    return load_scenario(DIAGRAMS / "zmp_walking.yaml")


def _walk(scenario, seconds, monkeypatch=None):
    """(the tick's planner inputs wired, the loggers, the run's log); with `monkeypatch`, on
    the wiring before (the references read and logged each tick)."""
    if monkeypatch is None:
        built, context, log = closed_loop_run(scenario, seconds)
    else:
        with monkeypatch.context() as before:
            before.setattr(drake_biped.tasks.registry, "plan_output", lambda builder, p: None)
            built, context, log = closed_loop_run(scenario, seconds)
    controller = built.controller.GetMyContextFromRoot(context)
    wired = {
        name: built.controller.GetInputPort(name).HasValue(controller)
        for name in ("plan", "com_reference")
    }
    return wired, built.loggers, log


@pytest.mark.parametrize(
    "seconds, period",
    [
        (0.45, None),  # the run ends between re-plans (0.4 and 0.5 s)
        (0.4, None),  # on one (the simulator's last step does not re-plan)
        (0.45, 0.01),  # a logger every 10 ticks
    ],
)
def test_the_references_after_the_run_are_the_in_loop_ones_to_the_bit(
    zmp_walk, seconds, period, monkeypatch
):
    scenario = dataclasses.replace(zmp_walk, logging=LoggingConfig(None, period))
    wired, loggers, log = _walk(scenario, seconds)
    assert wired == {"plan": True, "com_reference": False}
    assert isinstance(loggers["zmp_reference"], ReferenceLog)
    wired_before, loggers_before, before = _walk(scenario, seconds, monkeypatch)
    assert wired_before == {"plan": False, "com_reference": True}
    assert isinstance(loggers_before["zmp_reference"], VectorLogSink)
    arrays = log_signals(log)
    assert {"zmp_reference", "com_reference"} <= arrays.keys()
    assert arrays["zmp_reference"].shape == (len(log.t), 3)
    assert len(np.unique(arrays["com_reference"][:, 0])) > len(log.t) // 2  # it moves
    assert differing_arrays(log, before) == []


def test_with_the_com_velocity_filter_the_tick_shares_the_references(monkeypatch):
    """The filter evaluates the references every filter step: the tick reads them too; the
    record's are still computed after the run, the in-loop ones to the bit."""
    scenario = load_scenario(DIAGRAMS / "studies" / "zmp_walking_com_velocity_filter.yaml")
    wired, loggers, log = _walk(scenario, 0.45)
    assert wired == {"plan": False, "com_reference": True}
    assert isinstance(loggers["com_reference"], ReferenceLog)
    assert differing_arrays(log, _walk(scenario, 0.45, monkeypatch)[2]) == []


@pytest.mark.slow
def test_the_pushed_walk_logs_the_same_bits_on_the_plan(zmp_walk, monkeypatch):
    """The pushed ZMP walk of tests/test_loop_identity.py, 2.5 s, on both wirings: every
    logged signal equal to the bit (push force and references included)."""
    pushed = dataclasses.replace(zmp_walk, push=PushConfig(60.0, AtTime(1.5), 0.1))
    wired, _, log = _walk(pushed, 2.5)
    assert wired["plan"] and np.max(log.extra["push_force"]) == 60.0
    assert differing_arrays(log, _walk(pushed, 2.5, monkeypatch)[2]) == []
