"""The loop's benchmark plumbing (drake_biped/bench/loop.py): what it times and how it adds up;
never a timing assertion."""

import pytest

from drake_biped.bench import loop
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.scenario import load_scenario
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor


@pytest.fixture(scope="module")
def walk():
    return load_scenario(DIAGRAMS / "zmp_walking.yaml")


def test_the_wall_time_per_step_is_the_tick_the_pieces_and_the_rest(walk):
    for clock in ("cpu", "wall"):
        row = loop.loop_breakdown(walk, 0.05, bare=False, clock=clock)
        pieces = [key for key in row if key.endswith("[us/step]")]
        assert {"COM sensor [us/step]", "foot wrench sensor [us/step]"} <= set(pieces)
        assert "planner outputs [us/step]" in pieces and "run monitor [us/step]" in pieces
        total = row["tick_per_step_us"] + sum(row[k] for k in pieces) + row["unattributed_us"]
        assert total == pytest.approx(row["per_step_us"])
        assert row["tick_per_step_us"] + row["rest_of_loop_us"] == pytest.approx(total)
        assert row["clock"] == clock and row["sim_time_s"] == pytest.approx(0.05)


def test_without_loggers_or_monitor_their_pieces_are_not_called():
    stand = load_scenario(DIAGRAMS / "stand.yaml")  # no planner: the COM is for its logger
    row = loop.loop_breakdown(stand, 0.02)
    assert "COM sensor [calls]" not in row  # the record's COM comes from the state log
    assert row["COM after the run [us/step]"] > 0.0
    with loop.com_logged_in_loop():
        assert loop.loop_breakdown(stand, 0.02, bare=False)["COM sensor [calls]"] == 21  # a tick
        row = loop.loop_breakdown(stand, 0.02, loggers="none", monitor=False, bare=False)
    assert row["COM sensor [calls]"] == 1  # the silenced logger's one sample, at t = 0
    assert "run monitor [us/step]" not in row


def test_the_profiler_puts_every_method_back():
    before = FootWrenchSensor.__dict__["_update"]
    with loop.LoopProfiler():
        assert FootWrenchSensor.__dict__["_update"] is not before
    assert FootWrenchSensor.__dict__["_update"] is before


def test_other_systems_are_built_only_inside_systems_from(walk, monkeypatch):
    import sys
    from pathlib import Path

    import drake_biped.diagram

    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    with loop.systems_from("loop_before") as callbacks:
        frozen = drake_biped.diagram.FootWrenchSensor
        assert frozen.__module__ == "loop_before.foot_wrench_sensor"
        assert ("foot wrench sensor", "loop_before.foot_wrench_sensor") in {
            (label, module) for label, module, *_ in callbacks
        }
        row = loop.loop_breakdown(walk, 0.02, bare=False, callbacks=callbacks)
        assert row["foot wrench sensor [us/step]"] > 0
    assert drake_biped.diagram.FootWrenchSensor is FootWrenchSensor
    assert "loop_before" in sys.modules


def test_the_bench_rows_share_their_columns():
    rows = loop.bench_loop(0.02, stems=("stand", "zmp_walking"))
    assert [r["scenario"] for r in rows] == ["stand", "zmp_walking"]
    assert list(rows[0]) == list(rows[1])
    assert rows[0]["planner outputs [us/step]"] != rows[0]["planner outputs [us/step]"]  # NaN


def test_the_tight_a_b_calls_each_piece_of_each_variant(walk, monkeypatch):
    import contextlib
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    variants = {"before": lambda: loop.systems_from("loop_before"), "after": contextlib.nullcontext}
    result = loop.tight_ab(walk, 0.01, variants, batches=1, size=2)
    pieces = {"COM sensor", "foot wrench sensor", "planner outputs"}  # unpushed: no injector
    assert set(result) == {"before", "after"} and all(set(r) == pieces for r in result.values())
