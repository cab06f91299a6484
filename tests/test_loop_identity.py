"""The loop around the controller tick (sensors, planner, push injector, loggers) was made
cheaper without changing a simulated number: the first 2.5 s of the ZMP walk, the unified QP
and the human-inspired CLF-QP walk, and two pushed walks (a time trigger on the ZMP walk, a
phase trigger on a chosen step of the human walk), built with today's systems and with the
ones before the change (tests/loop_before/, frozen at commit 125c078), log the same bits in
every signal of their records (state, torques, foot wrenches, COM, the planner's references,
the push force, the task's outputs, the diagnostics less their wall-clock entries). Before,
the COM sensor's `com` output was logged in the loop; now the record computes it from the state
log after the run (diagram.FROM_STATE_LOG), and the ZMP walks' references from the planner's
plan logged at its re-plans (systems/plan_log.py; the frozen planner has no plan ports: its
references are logged in the loop and read by the tick): the same bits. Both walks run in this
process on the same controller, so the comparison holds whatever the controller's code is."""

import dataclasses

import numpy as np
import pytest
from conftest import log_signals as signals
from loop_before import com_sensor, foot_wrench_sensor, lipm_mpc_planner, push_injector
from pydrake.systems.primitives import VectorLogSink
from same_run import differing_arrays

import drake_biped.diagram
import drake_biped.tasks.registry
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.bench.loop import closed_loop_run
from drake_biped.diagram import build_diagram
from drake_biped.scenario import AtPhase, AtTime, PushConfig, load_scenario

WALKS = {
    "zmp_walking": None,
    "unified_qp": None,
    "nominal_clf_qp": None,
    "zmp_walking pushed at 1.5 s": PushConfig(60.0, AtTime(1.5), 0.1),
    "nominal_clf_qp pushed on step 2": PushConfig(300.0, AtPhase(0.21, step=2), 0.1),
}
DURATION = 2.5  # [s]: past the first touchdown of the human walk, into the ZMP walks' first step


def walk(scenario):
    return closed_loop_run(scenario, scenario.duration)[2]


@pytest.mark.slow
@pytest.mark.parametrize("walk_name", WALKS)
def test_a_short_walk_logs_the_same_bits_as_with_the_systems_before(walk_name, monkeypatch):
    stem = walk_name.split()[0]
    scenario = load_scenario(DIAGRAMS / f"{stem}.yaml")
    scenario = dataclasses.replace(scenario, duration=DURATION)
    if WALKS[walk_name] is not None:
        scenario = dataclasses.replace(scenario, push=WALKS[walk_name])
    after_log = walk(scenario)
    after = signals(after_log)
    with monkeypatch.context() as before:
        for module in (drake_biped.diagram, drake_biped.tasks.registry):
            for frozen, name in (
                (com_sensor, "CenterOfMassSensor"),
                (foot_wrench_sensor, "FootWrenchSensor"),
                (lipm_mpc_planner, "LipmMpcPlanner"),
                (push_injector, "PushInjector"),
            ):
                if hasattr(module, name):
                    before.setattr(module, name, getattr(frozen, name))
        # The frozen COM sensor takes a plant alone; the diagram's is the controller's, whose
        # context holds its default parameters when there is no model error.
        before.setattr(
            drake_biped.diagram,
            "CenterOfMassSensor",
            lambda plant, plant_context=None: com_sensor.CenterOfMassSensor(plant),
        )
        # The frozen foot-wrench sensor always computes the moments (every walk here logs them).
        before.setattr(
            drake_biped.diagram,
            "FootWrenchSensor",
            lambda plant, period, moments=True: foot_wrench_sensor.FootWrenchSensor(plant, period),
        )
        before.setattr(drake_biped.diagram, "FROM_STATE_LOG", ())  # the COM logged in the loop
        built = build_diagram(scenario)
        assert "com" in built.loggers
        # The frozen planner's references: logged in the loop (today's: after the run).
        assert stem != "zmp_walking" or type(built.loggers["zmp_reference"]) is VectorLogSink
        assert isinstance(
            built.diagram.GetSubsystemByName("foot_wrench_sensor"),
            foot_wrench_sensor.FootWrenchSensor,
        )
        reference_log = walk(scenario)
    reference = signals(reference_log)
    assert after.keys() == reference.keys() and "com" in after
    if WALKS[walk_name] is not None:  # the push happened
        assert np.max(after["push_force"]) == WALKS[walk_name].force
    assert len(after["t"]) == round(DURATION / scenario.controller.period) + 1
    differ = differing_arrays(after_log, reference_log)
    gap = np.max(np.abs(after["q"] - reference["q"]))
    assert not differ, f"{walk_name}: {differ} differ (positions by up to {gap:.3g})"
