"""The push bisection (analysis/push_bisection.bisect_force) on synthetic survival rules."""

import math

import pytest

from drake_biped.analysis.push_bisection import Trial, bisect_force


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
