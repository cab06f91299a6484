"""The record computes the COM once per run: from the state log after the run (collect_log),
reused by the judge's kinematics (records.log_kinematics) to the same bits, and not at all when
the scenario's `logging.signals` leave it out (the judge then computes its x and z alone)."""

import dataclasses
import json

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_biped.analysis import records
from drake_biped.analysis.judge import judge, run_geometry
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import LoggingConfig, load_scenario

DURATION = 0.05  # [s]
RECORD = ["state", "actuation", "diagnostics", "foot_wrench", "other_contacts"]


@pytest.fixture(scope="module")
def walk():
    return dataclasses.replace(load_scenario(DIAGRAMS / "zmp_walking.yaml"), duration=DURATION)


def simulate(scenario):
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(DURATION)
    return built, context


def collect(built, context):
    return records.collect_log(
        built.loggers,
        context,
        built.plant,
        built.scenario.model,
        built.controller.task.tracked,
        built.from_state_log,
    )


def test_the_judge_reuses_the_log_s_com_which_has_com_trajectory_s_bits(walk, monkeypatch):
    built, context = simulate(walk)
    assert built.from_state_log == ("com",)
    log = collect(built, context)
    geometry = run_geometry(walk)
    recomputed = records.log_kinematics(geometry.plant, log.q)
    assert np.array_equal(log.extra["com"][:, :2], recomputed.com)
    assert np.ptp(recomputed.com[:, 0]) > 0.0  # the COM moved: a comparison of values
    first_only = records.com_trajectory
    with monkeypatch.context() as m:  # the judge does not compute the COM again (its check:
        m.setattr(  # the first sample alone)
            records, "com_trajectory", lambda p, q: first_only(p, q) if len(q) == 1 else _never()
        )
        found, kinematics = judge(log, geometry)
    assert np.array_equal(kinematics.com, recomputed.com)
    assert np.array_equal(kinematics.soles, recomputed.soles)
    without = {name: data for name, data in log.extra.items() if name != "com"}
    again = judge(dataclasses.replace(log, extra=without), geometry)[0]  # it computes it
    assert json.dumps(found, default=str) == json.dumps(again, default=str)  # (NaN: equal)


def test_a_log_s_com_that_is_not_the_plant_s_is_computed_again(walk):
    """Records from before the COM came from the state log logged the controller's estimate
    (under a model error, the model's COM): the judge does not take that for the plant's."""
    built, context = simulate(walk)
    log = collect(built, context)
    geometry = run_geometry(walk)
    truth = records.log_kinematics(geometry.plant, log.q).com
    estimate = log.extra["com"].copy()
    estimate[:, 0] += 1e-3  # a model's COM 1 mm forward
    old = dataclasses.replace(log, extra={**log.extra, "com": estimate})
    assert np.array_equal(judge(old, geometry)[1].com, truth)


def test_a_record_without_the_com_in_its_signals_never_computes_its_velocity(walk, monkeypatch):
    built, context = simulate(dataclasses.replace(walk, logging=LoggingConfig(RECORD)))
    assert built.from_state_log == () and "com" not in built.loggers
    monkeypatch.setattr(records, "com_states", _never)
    log = collect(built, context)
    assert "com" not in log.extra
    found, kinematics = judge(log, run_geometry(walk))
    assert kinematics.com.shape == (len(log.t), 2) and np.isfinite(kinematics.com).all()


def _never(*args):
    raise AssertionError("the COM computed again")
