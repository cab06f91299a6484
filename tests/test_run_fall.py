"""run.RunMonitor on a real diagram: it reads the hip height and the torso pitch from the
discrete plant's state entries (not GetPositions' copy) and stops the run at the step that
breaks a rule, with GetPositions' reading (tests/test_run_monitor.py checks every rule on
scripted runs)."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.run import PushRules, RunMonitor, simulate
from drake_biped.scenario import AtTime, PushConfig, load_scenario


@pytest.fixture(scope="module")
def walk():
    return dataclasses.replace(load_scenario(DIAGRAMS / "zmp_walking.yaml"), duration=0.2)


def test_a_hip_below_the_threshold_stops_the_run_at_once_with_the_plant_s_hip(walk):
    high = dataclasses.replace(walk, metrics=dataclasses.replace(walk.metrics, fall_hip_height=2.0))
    simulation = simulate(high, progress=False)
    plant = simulation.built.plant
    q0 = simulation.built.initial_positions
    hip = q0[plant.GetJointByName("base").position_start() + 1]
    assert simulation.run["fell"] and simulation.run["sim_time_s"] == pytest.approx(0.001)
    assert simulation.run["fall"]["reason"] == f"hip height {hip:.3f} m below 2.0 m"
    assert len(simulation.log.t) == 2  # t = 0 and the first step's end


def test_the_walk_s_start_runs_to_its_end(walk):
    simulation = simulate(walk, progress=False)
    assert not simulation.run["fell"] and simulation.run["sim_time_s"] == pytest.approx(0.2)


def test_the_torso_rule_reads_the_plant_s_pitch_from_the_push_on(walk):
    pushed = dataclasses.replace(walk, push=PushConfig(10.0, AtTime(0.05), 0.01))
    built = build_diagram(pushed)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    rules = PushRules(step=0, touchdowns=100, min_step_time=0.25, fall_torso_angle=1e-9)
    monitor = RunMonitor(built, pushed.duration, push=rules)
    simulator.set_monitor(monitor)
    simulator.AdvanceTo(pushed.duration)
    pitch = built.plant.GetPositions(built.plant.GetMyContextFromRoot(context))[
        built.plant.GetPositionNames(add_model_instance_prefix=False).index("base_qz")
    ]
    assert monitor.fall["reason"] == "torso pitch beyond 1e-09 rad" and abs(pitch) > 1e-9
    assert monitor.fall["time"] == pytest.approx(0.05) == context.get_time()


def test_the_torso_rule_stops_at_the_tick_the_pitch_crosses_its_angle(walk):
    """The rule reads the pitch entry itself (review: a threshold of 1e-9 rad tripped on any
    entry): a threshold the pitch crosses some ticks after the push, which the joints' entries
    beside it exceed at once, stops the run at that crossing."""
    pushed = dataclasses.replace(walk, push=PushConfig(10.0, AtTime(0.05), 0.01))

    def run(angle):
        built = build_diagram(pushed)
        simulator = Simulator(built.diagram)
        context = simulator.get_mutable_context()
        built.set_initial_state(context)
        rules = PushRules(step=0, touchdowns=100, min_step_time=0.25, fall_torso_angle=angle)
        monitor = RunMonitor(built, pushed.duration, push=rules)
        plant = built.plant
        i = plant.GetJointByName("base").position_start() + 2  # the pitch
        trace = []

        def recording(root):
            q = plant.GetPositions(plant.GetMyContextFromRoot(root))
            trace.append((root.get_time(), abs(q[i]), float(np.min(np.abs(q[i + 1 : i + 7])))))
            return monitor(root)

        simulator.set_monitor(recording)
        simulator.AdvanceTo(pushed.duration)
        return monitor, np.array(trace)

    _, trace = run(10.0)  # never trips: the pitch's course
    after = trace[trace[:, 0] >= 0.05 - 1e-9]
    angle = 0.5 * after[:, 1].max()
    crossing = after[np.argmax(after[:, 1] > angle), 0]
    assert crossing > 0.06  # well after the push's start
    assert after[0, 2] > angle  # every joint entry beside the pitch exceeds it at the push
    monitor, _ = run(angle)
    assert monitor.fall["reason"] == f"torso pitch beyond {angle} rad"
    assert monitor.fall["time"] == pytest.approx(crossing, abs=1e-9)
