"""diagrams/studies/tick_tail.py: its attribution of slow ticks to causes (synthetic ticks with
one known cause each), and its recorder on a short closed loop. No timing assertion."""

import gc
from pathlib import Path

import numpy as np
import pytest
from script_modules import load_script

import drake_biped.diagram
import drake_biped.run
from drake_biped.bench.tick import PIECES
from drake_biped.control.qp import ParametricQp
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController

ROOT = Path(__file__).resolve().parent.parent


def _study():
    return load_script("diagrams/studies/tick_tail.py")


def _ticks(n=200, period=1e-3, wall=300e-6):
    """n ticks of `wall` s each, one every `period` s, no cause."""
    ticks = {
        "t": period * np.arange(n),
        "start": period * np.arange(n),
        "wall": np.full(n, wall),
        "cpu": np.full(n, wall),
        "switches": np.zeros(n, int),
        "switches_before": np.zeros(n, int),
        "faults": np.zeros(n, int),
        "mode": np.zeros(n),
        "iterations": np.full(n, 3.0),
        "fallback": np.zeros(n, bool),
    }
    for piece in (*PIECES, "tick"):
        ticks[piece] = np.zeros(n)
    return ticks


def test_each_slow_tick_gets_its_cause():
    study = _study()
    ticks = _ticks()
    slow = {10: "preempted", 20: "gc", 30: "mode switch", 40: "re-plan", 50: "iterations",
            60: "none", 70: "page faults", 80: "fallback", 90: "switched before",
            100: "off CPU"}  # fmt: skip
    for i in slow:
        ticks["wall"][i] = ticks["tick"][i] = 2e-3
        ticks["cpu"][i] = 2e-3
    ticks["switches"][10] = 1
    ticks["cpu"][10] = 300e-6  # off the core for the rest
    collections = [
        (ticks["start"][20] + 1e-4, ticks["start"][20] + 3e-4, 1),  # inside tick 20
        (ticks["start"][25] + 5e-4, ticks["start"][25] + 6e-4, 0),  # between ticks 25 and 26
    ]
    ticks["mode"][30:] = 1  # the switch's tick
    replans = [ticks["start"][40] - 1e-4]  # after tick 39 ended, before tick 40
    ticks["iterations"][50] = 12
    ticks["faults"][70] = 40
    ticks["fallback"][80] = True
    ticks["switches_before"][90] = 2
    ticks["cpu"][100] = 300e-6  # no switch counted
    row = study.attribute(ticks, collections, replans)
    first = row["slow"]["first"]
    assert row["slow"]["count"] == len(slow)
    assert first == {cause: 1 for cause in (*study.CAUSES, "none")}
    assert row["slow"]["gc_generations"] == {0: 0, 1: 1, 2: 0}  # not the one between ticks
    assert row["slow"]["excess_us"]["tick"] == pytest.approx(2000.0)
    assert row["preempted"] == 1
    assert row["kept_top1"]["first"]["preempted"] == 0 < row["kept_top1"]["count"]
    # The 1 % slowest of 199 ticks (the first left out): at or above the p99.
    assert row["top1"]["count"] == np.sum(ticks["wall"][1:] >= np.percentile(ticks["wall"][1:], 99))


def test_the_tail_of_the_ticks_that_kept_their_core_leaves_the_preempted_out():
    study = _study()
    ticks = _ticks()
    ticks["wall"][[10, 20, 30]] = 2e-3
    ticks["switches"][[10, 20, 30]] = 1
    row = study.attribute(ticks, [], [])
    assert row["wall_p99_ratio"] > 2.5 and row["kept_core_p99_ratio"] == 1.0
    assert row["cpu_p99_ratio"] == 1.0 and row["preempted"] == 3


def test_a_mode_switch_marks_its_tick_and_the_next_ones():
    study = _study()
    ticks = _ticks(20)
    ticks["mode"][5:] = 2
    flags = study.cause_flags(ticks, np.empty((0, 3)), [])
    expected = np.zeros(20, bool)
    expected[5 : 5 + study.AFTER_SWITCH] = True
    assert np.array_equal(flags["mode switch"], expected)
    assert not flags["gc"].any() and not flags["re-plan"].any()


@pytest.mark.parametrize("variant", _study().VARIANTS)
def test_the_recorder_records_every_tick_and_restores_what_it_wrapped(variant):
    study = _study()
    tick, fallback = QpController.__dict__["_tick"], ParametricQp.__dict__["_solve_fallback"]
    callbacks, threshold = list(gc.callbacks), gc.get_threshold()
    scenario = load_scenario(ROOT / "diagrams" / "studies" / "zmp_walking_daqp.yaml")
    row = study.tail_run(scenario, 0.05, variant)
    assert row["ticks"] == 50  # 51 ticks at 0, 1, ..., 50 ms, the first left out
    assert row["wall_median_us"] > 0 and row["cpu_median_us"] > 0 and not row["fell"]
    assert QpController.__dict__["_tick"] is tick
    assert ParametricQp.__dict__["_solve_fallback"] is fallback
    assert gc.callbacks == callbacks and gc.isenabled() and not gc.get_freeze_count()
    assert gc.get_threshold() == threshold
    assert drake_biped.run.build_diagram is drake_biped.diagram.build_diagram
