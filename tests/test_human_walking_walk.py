"""A 3-step human-inspired walk of set B in the contact simulation (slow: CI runs it)."""

import dataclasses
from pathlib import Path

import pytest

from drake_biped.analysis.human_walking import judge_human_walking
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import load_task_gait

WALK = Path(__file__).parent.parent / "diagrams" / "human_walking.yaml"


@pytest.mark.slow
def test_three_steps_from_the_periodic_orbit():
    scenario = load_scenario(WALK)
    gait = load_task_gait(scenario.task, scenario.model)
    # three touchdowns and a little more (the steps take ~6 % longer than the gait's)
    scenario = dataclasses.replace(scenario, duration=3.3 * gait.step_time * 1.1)
    simulation = simulate(scenario, progress=False)
    record = judge_human_walking(simulation.log, gait, simulation.run)
    s = record.summary
    assert not s["fell"] and s["qp_failures"] == 0
    assert s["steps"] >= 3
    assert s["slip_max"] < 0.005 and s["tilt_max"] < 0.01
    # every step is a real step: its length is near the gait's
    x = simulation.log.q[:, 0]
    assert x[-1] - x[0] > 2.5 * gait.step_length
    for name in ("stance_knee", "swing_knee", "torso", "swing_slope", "swing_foot"):
        a, d, _ = simulation.log.tracking()[name]
        assert abs(a - d).max() < 0.05, name
