"""Whether two run logs are the same run to the bit: one check for the tests that compare a
run with another version's or another wiring's (tests/test_loop_identity.py,
tests/test_planner_plan_port.py)."""

import numpy as np
from conftest import log_signals


def differing_arrays(log, reference) -> list[str]:
    """The names of the arrays (conftest.log_signals: the diagnostics less their wall-clock
    entries) in which two run logs differ, or that one of them lacks: [] for the same run."""
    a, b = log_signals(log), log_signals(reference)
    return sorted(
        name
        for name in a.keys() | b.keys()
        if name not in a or name not in b or not np.array_equal(a[name], b[name])
    )
