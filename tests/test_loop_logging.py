"""A scenario's `logging` (scenario.LoggingConfig): which signals the diagram logs and how
often; logging less leaves the simulated trajectory as it was, bit for bit."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_biped.analysis.records import collect_log
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import LoggingConfig, ScenarioError, load_scenario, load_scenario_string

SWEEP_SIGNALS = ["state", "diagnostics", "centroidal_momentum"]  # what a sweep's judge reads


def logs_of(scenario, duration: float) -> dict:
    built = build_diagram(dataclasses.replace(scenario, duration=duration))
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(duration)
    return {name: logger.FindLog(context) for name, logger in built.loggers.items()}


@pytest.fixture(scope="module")
def human_walk():
    return load_scenario(DIAGRAMS / "nominal_clf_k_qp.yaml")


@pytest.fixture(scope="module")
def every_signal(human_walk):
    """0.3 s of the walk logging every signal each tick: what the two runs logging less are
    compared to (one simulation for both tests)."""
    return logs_of(human_walk, 0.3)


def test_by_default_every_signal_is_logged_each_tick(human_walk):
    loggers = build_diagram(human_walk).loggers
    assert {"state", "actuation", "diagnostics", "foot_wrench", "other_contacts"} <= set(loggers)
    assert set(SWEEP_SIGNALS) <= set(loggers)
    assert "com" not in loggers  # from the state log (tests/test_loop_identity.py: the same bits)


def test_the_record_s_com_is_the_sensor_s_output_at_each_logged_state(human_walk):
    built = build_diagram(dataclasses.replace(human_walk, duration=0.05))
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(0.05)
    log = collect_log(built.loggers, context, built.plant, human_walk.model, ())
    sensor = built.diagram.GetSubsystemByName("com_sensor")
    now = sensor.GetOutputPort("com").Eval(sensor.GetMyContextFromRoot(context))
    assert log.t[-1] == context.get_time() and log.extra["com"].shape == (len(log.t), 4)
    np.testing.assert_array_equal(log.extra["com"][-1], now)  # the last sample: this state
    assert np.any(log.extra["com"][:, 2] != 0.0)  # velocities, not zeros


def test_the_com_comes_from_the_state_log_so_it_needs_the_state(human_walk):
    built = build_diagram(dataclasses.replace(human_walk, logging=LoggingConfig(["state", "com"])))
    assert list(built.loggers) == ["state"]
    with pytest.raises(ScenarioError, match="com comes from the state log"):
        build_diagram(dataclasses.replace(human_walk, logging=LoggingConfig(["com"])))


def test_the_zmp_walk_s_references_come_from_the_plan_log_so_they_need_the_state():
    zmp_walk = load_scenario(DIAGRAMS / "zmp_walking.yaml")
    built = build_diagram(
        dataclasses.replace(zmp_walk, logging=LoggingConfig(["zmp_reference", "state"]))
    )
    assert list(built.loggers) == ["zmp_reference", "state"]  # the scenario's order
    assert built.diagram.HasSubsystemNamed("planner_plan_logger")  # the one in the loop
    assert not built.diagram.HasSubsystemNamed("zmp_reference_logger")
    unplanned = build_diagram(dataclasses.replace(zmp_walk, logging=LoggingConfig(["state"])))
    assert not unplanned.diagram.HasSubsystemNamed("planner_plan_logger")
    with pytest.raises(ScenarioError, match="com_reference comes from the plan log"):
        build_diagram(dataclasses.replace(zmp_walk, logging=LoggingConfig(["com_reference"])))


def test_a_sweep_logs_its_three_signals_and_the_same_state(human_walk, every_signal):
    every = every_signal
    few = logs_of(dataclasses.replace(human_walk, logging=LoggingConfig(SWEEP_SIGNALS)), 0.3)
    assert list(few) == SWEEP_SIGNALS
    wall_clock = ("qp_solve_time", "tick_time")
    results = [i for i, name in enumerate(DIAGNOSTICS) if name not in wall_clock]
    for name in SWEEP_SIGNALS:
        np.testing.assert_array_equal(few[name].sample_times(), every[name].sample_times())
        rows = results if name == "diagnostics" else slice(None)  # not the wall-clock times
        np.testing.assert_array_equal(few[name].data()[rows], every[name].data()[rows])


def test_a_longer_period_samples_the_same_trajectory_less_often(human_walk, every_signal):
    every = every_signal["state"]
    coarse = logs_of(dataclasses.replace(human_walk, logging=LoggingConfig(["state"], 0.01)), 0.3)
    coarse = coarse["state"]
    assert coarse.num_samples() == 31  # t = 0, 0.01, ..., 0.3
    index = np.searchsorted(every.sample_times(), coarse.sample_times() - 1e-9)
    np.testing.assert_allclose(every.sample_times()[index], coarse.sample_times(), atol=1e-12)
    np.testing.assert_array_equal(every.data()[:, index], coarse.data())


def test_an_unknown_signal_is_named_with_the_scenario_s_signals(human_walk):
    config = LoggingConfig(["state", "zmp_reference"])  # the ZMP walk's, not this task's
    with pytest.raises(ScenarioError, match="zmp_reference not among .*centroidal_momentum"):
        build_diagram(dataclasses.replace(human_walk, logging=config))


def test_the_logging_period_must_lie_on_the_plant_s_grid():
    base = (DIAGRAMS / "stand.yaml").read_text()
    loaded = load_scenario_string(base + "logging:\n  signals: [state]\n  period: 0.005\n")
    assert loaded.logging == LoggingConfig(["state"], 0.005)
    for period, message in ((0.0015, "multiple of plant_config.time_step"), (-1.0, "positive")):
        with pytest.raises(ScenarioError, match=message):
            load_scenario_string(base + f"logging:\n  period: {period}\n")
