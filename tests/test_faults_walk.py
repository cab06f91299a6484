"""A short human-inspired walk under sensor faults and failed solves (slow: CI runs it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drake_biped.fault_injection import InjectedSolveFailures
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import WALKING_STATE

ROOT = Path(__file__).resolve().parent.parent
NAN_TIME = 1.5  # [s]


@pytest.mark.slow
def test_the_clf_qp_walks_on_through_noise_delay_a_nan_and_failed_solves():
    scenario = load_scenario(ROOT / "diagrams" / "studies" / "human_walking_faults.yaml")
    faults = scenario.faults
    assert (faults.velocity_noise, faults.delay_ticks, faults.nan_times) == (0.05, 1, [NAN_TIME])
    assert faults.qp_failure_rate == 0.01 and scenario.duration == 3.0
    simulation = simulate(scenario, progress=False)
    log = simulation.log
    assert not simulation.run["fell"] and not simulation.run["stopped_early"]
    assert log.extra["walking_state"][-1, WALKING_STATE.index("steps")] >= 4
    # Every tick the faults failed is held and counted (sample i shows the tick at t[i - 1]).
    period = scenario.controller.period
    injected = InjectedSolveFailures(faults.seed, faults.qp_failure_rate, period)
    failed = [
        i + 1
        for i, t in enumerate(log.t[:-1])
        if injected.fails(t) or round(t / period) == round(NAN_TIME / period)
    ]
    assert len(failed) >= 20  # about 1 % of 3000 ticks, and the NaN
    increments = np.diff(log.diagnostic("num_failures"))
    for i in failed:
        assert increments[i - 1] == 1 and log.diagnostic("qp_ok")[i] == 0.0
        np.testing.assert_array_equal(log.u[i], log.u[i - 1])
    assert log.diagnostic("num_failures")[-1] >= len(failed)
    assert np.isfinite(log.q).all() and np.isfinite(log.u).all()
