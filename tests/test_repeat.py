"""Repeatability: the same scenario run twice gives bitwise-identical logs.

Compared: every logged array (t, q, v, u, foot wrenches, other contacts, the extra task logs and
every diagnostic) except the two wall-clock measurements (qp_solve_time, tick_time), which time
the machine, not the run. Twice in one process (no state leaks between runs: caches, warm
starts) and in two processes with different hash seeds (no dependence on set or dict order).
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import log_signals

from drake_biped.analysis.records import RunLog, load_log
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
# Past the initial double support into the first step: MPC replans, a contact switch, a swing.
CASES = {"stand": 0.3, "zmp_walking": 1.3, "unified_qp": 1.3}


def assert_bitwise_equal(a: RunLog, b: RunLog) -> None:
    first, second = log_signals(a), log_signals(b)
    assert first.keys() == second.keys()
    for key in first:
        x, y = np.ascontiguousarray(first[key]), np.ascontiguousarray(second[key])
        assert x.shape == y.shape and x.dtype == y.dtype, key
        assert x.tobytes() == y.tobytes(), f"{key} differs (max |diff| {np.nanmax(abs(x - y))})"
    assert (a.q_names, a.v_names, a.u_names, a.tracked) == (
        b.q_names,
        b.v_names,
        b.u_names,
        b.tracked,
    )


def _run(name: str, duration: float) -> RunLog:
    scenario = load_scenario(ROOT / "diagrams" / f"{name}.yaml")
    return simulate(dataclasses.replace(scenario, duration=duration), progress=False).log


@pytest.mark.parametrize(  # the walks slow-marked (CI runs them), the 0.3 s stand not
    "name", [pytest.param(n, marks=() if n == "stand" else pytest.mark.slow) for n in sorted(CASES)]
)
def test_same_scenario_twice_in_one_process_is_bitwise_identical(name):
    first = _run(name, CASES[name])
    second = _run(name, CASES[name])
    assert len(first.t) == round(CASES[name] / 0.001) + 1  # the run really went that far
    assert_bitwise_equal(first, second)


def test_the_comparison_sees_a_one_ulp_difference():
    log = _run("stand", 0.05)
    other = dataclasses.replace(log, q=log.q.copy())
    other.q[-1, 0] = np.nextafter(other.q[-1, 0], np.inf)
    with pytest.raises(AssertionError, match="q differs"):
        assert_bitwise_equal(log, other)


# apps/simulate.py's run and record less the figures (drawn from the log after it is written;
# the app's errors: tests/test_fuzz_scenarios.py, its whole run: CI's `make demo`): 3 s less each.
_RECORD = """
import dataclasses, sys
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario
scenario = dataclasses.replace(load_scenario(sys.argv[1]), duration=float(sys.argv[2]))
run_scenario(scenario, sys.argv[3], progress=False, save_figures=False)
"""


@pytest.mark.slow  # two walks of 1.1 s in fresh interpreters
def test_two_processes_with_different_hash_seeds_write_identical_logs(tmp_path):
    logs = []
    for hash_seed in ("1", "2"):
        out = tmp_path / f"run{hash_seed}"
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        subprocess.run(
            [sys.executable, "-c", _RECORD, str(ROOT / "diagrams" / "zmp_walking.yaml")]
            + ["1.1", str(out)],
            check=True,
            env=env,
            capture_output=True,
            timeout=600,
        )
        logs.append(load_log(out / "log.npz"))
    assert_bitwise_equal(*logs)
