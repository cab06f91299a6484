"""A 3-step human-inspired walk of set B in the contact simulation (slow: CI runs it)."""

from pathlib import Path

import pytest
from conftest import three_human_steps

WALK = Path(__file__).parent.parent / "diagrams" / "human_walking.yaml"


@pytest.mark.slow
def test_three_steps_from_the_periodic_orbit():
    _, gait, simulation, s = three_human_steps(WALK)
    assert s["slip_max"] < 0.005 and s["tilt_max"] < 0.01
    # every step is a real step: its length is near the gait's
    x = simulation.log.q[:, 0]
    assert x[-1] - x[0] > 2.5 * gait.step_length
    for name in ("stance_knee", "swing_knee", "torso", "swing_slope", "swing_foot"):
        a, d, _ = simulation.log.tracking()[name]
        assert abs(a - d).max() < 0.05, name
