"""The loop around the controller tick (sensors, planner, loggers) changes no simulated number:
the first 2.5 s of the ZMP walk, the unified QP and the human-inspired CLF-QP walk, every
signal of their records (state, torques, foot wrenches, COM, the planner's references, the
task's outputs, the diagnostics less their wall-clock entries) equal to the last bit to the run
recorded before the loop was made cheaper (drake_biped/bench/loop_reference.py, one record per
Drake version)."""

import numpy as np
import pytest

from drake_biped.bench import loop_reference

REFERENCE = loop_reference.load().get(loop_reference.drake_version())


@pytest.mark.slow
@pytest.mark.parametrize("stem,duration", loop_reference.RECORDED)
def test_a_short_walk_logs_the_same_bits_as_before(stem, duration):
    if REFERENCE is None:
        pytest.skip(
            f"no loop reference for drake {loop_reference.drake_version()}: record one with "
            "python -m drake_biped.bench.loop_reference"
        )
    expected = REFERENCE[stem]
    assert expected["duration"] == duration
    actual = loop_reference.fingerprint(stem, duration)
    differ = sorted(
        name
        for name in expected["logs"].keys() | actual["logs"].keys()
        if expected["logs"].get(name) != actual["logs"].get(name)
    )
    gap = np.max(np.abs(np.subtract(actual["final_state"], expected["final_state"])))
    assert not differ, f"{stem}: {differ} differ (final state by up to {gap:.3g})"
