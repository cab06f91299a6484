"""The push bisection (analysis/push_bisection.bisect_force) on synthetic survival rules, and
its trials (PushTrials, run.RunMonitor's push rules) on a short pushed walk."""

import dataclasses
import math
from pathlib import Path

import pytest

from drake_biped.analysis.push_bisection import PushTrials, Trial, bisect_force

ROOT = Path(__file__).resolve().parent.parent


def rule(survives):
    def trial(force):
        ok = survives(force)
        return Trial(force, force * 0.05, ok, "" if ok else "fell", 4, 0.0, 1.0, 0, 0.0)

    return trial


@pytest.mark.parametrize("limit", [1234.0, 300.0, 700.0])
def test_bisection_brackets_then_finds_the_limit_to_the_tolerance(limit):
    found = bisect_force(rule(lambda f: f <= limit), start=700.0, tolerance=0.05)
    assert found["survived"] <= limit < found["fell"]
    assert found["fell"] - found["survived"] <= 0.05 * found["survived"]
    assert found["monotone"]
    assert all(t.survived == (t.force <= limit) for t in found["trials"])


def test_a_limit_beyond_the_trials_is_reported_open_and_a_hole_below_flagged():
    found = bisect_force(rule(lambda f: True), start=700.0, max_trials=5, below=())
    assert found["fell"] == math.inf and found["survived"] == 700.0 * 2**4
    # survives 700 and 1400, falls at 2800; a hole at 0.5 of the limit found by the check
    holes = bisect_force(rule(lambda f: f < 2000.0 and not 900 < f < 1100), start=700.0)
    assert holes["survived"] < 2000.0 < holes["fell"]
    assert not holes["monotone"]
    assert any(not t.survived and 900 < t.force < 1100 for t in holes["trials"])


@pytest.mark.slow
def test_trials_of_one_diagram_survive_a_small_push_and_fall_from_a_large_one():
    """The chapter's pushed CLF-QP walk, pushed on step 1 (0.8 s) instead of 5: 400 N x 0.05 s
    is walked off (one step after the pushed one), 4000 N fells it; then 400 N again on the
    same diagram gives the same trial (each trial restarts from the default context)."""
    from drake_biped.scenario import load_scenario

    scenario = load_scenario(ROOT / "diagrams" / "push_clf_qp.yaml")
    trigger = dataclasses.replace(scenario.push.trigger, step=1)
    scenario = dataclasses.replace(
        scenario, push=dataclasses.replace(scenario.push, trigger=trigger)
    )
    trials = PushTrials(scenario, steps_after=1)
    small, large, again = trials.run(400.0), trials.run(4000.0), trials.run(400.0)
    assert small.survived and small.reason == "" and small.steps_after == 1
    assert 0.7 < small.push_start < small.end_time < small.push_start + 2.0
    assert not large.survived and large.reason and large.steps_after == 0
    assert large.push_start == small.push_start and large.end_time < small.end_time
    assert dataclasses.replace(again, wall_time=0.0) == dataclasses.replace(small, wall_time=0.0)
