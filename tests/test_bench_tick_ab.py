"""bench/tick.py's helpers of the A/B studies (diagrams/studies/human_tick_ab.py,
zmp_tick_ab.py): the patches set and put back, the profiler around a patched tick, the figures
and their table; no timing assertions."""

import types

import pytest

from drake_biped.bench import tick
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController


def test_patched_sets_its_values_and_puts_the_old_ones_back_after_an_error():
    module = types.SimpleNamespace(a=1, b=2)

    class Owner:
        x = "x"

    with pytest.raises(RuntimeError), tick.patched((module, "a", 10), (Owner, "x", "y")):
        assert (module.a, module.b, Owner.x) == (10, 2, "y")
        raise RuntimeError
    assert (module.a, module.b, Owner.x) == (1, 2, "x")


def test_profiled_runs_a_patched_tick_inside_the_profilers_tick():
    scenario = tick.with_solver(load_scenario(DIAGRAMS / "stand.yaml"), "daqp")
    original, inside = QpController.__dict__["_tick"], []

    def patched_tick(controller, context, discrete_state):
        inside.append(profiler._current is not None)  # a tick of the profiler's open
        return original(controller, context, discrete_state)

    with tick.profiled((QpController, "_tick", patched_tick)) as profiler:
        c, ctx = tick.fixed_input_context(build_diagram(scenario), 0.5)
        for _ in range(5):
            ctx.SetTime(0.5)  # invalidates the cached update: every Eval ticks
            c.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert inside == [True] * 5 and len(profiler.ticks) == 5
    assert all(t["solve"] > 0 for t in profiler.ticks)
    assert QpController.__dict__["_tick"] is original


def test_tick_stats_gives_each_pieces_median_and_10th_percentile_and_the_rest():
    # tick k: each piece k us, the tick 10 k us (k = 1..10, 20; not the mean): bookkeeping 6 k us
    ks = [*range(1, 11), 20]
    ticks = [dict.fromkeys(tick.PIECES, k * 1e-6) | {"tick": 10 * k * 1e-6} for k in ks]
    stats = tick.tick_stats(ticks)
    assert list(stats) == list(tick.TICK_COLUMNS)
    assert stats["tick"] == pytest.approx({"median": 60.0, "p10": 20.0})
    assert stats["bookkeeping"] == pytest.approx({"median": 36.0, "p10": 12.0})
    for piece in tick.PIECES:
        assert stats[piece] == pytest.approx({"median": 6.0, "p10": 2.0})


def test_the_ab_table_gives_the_median_over_rounds_old_against_new():
    def stats(median, p10):
        return {name: {"median": median, "p10": p10} for name in tick.TICK_COLUMNS}

    rounds = {"stand": {"old": [stats(1, 0), stats(3, 2), stats(11, 10)], "new": [stats(7, 6)]}}
    lines = tick.ab_markdown(rounds).splitlines()
    assert lines[0] == "| scenario | statistic | " + " | ".join(tick.TICK_COLUMNS) + " |"
    cells = len(tick.TICK_COLUMNS)
    assert lines[2:] == [
        "| stand | median | " + " | ".join(["3 / 7"] * cells) + " |",
        "| stand | p10 | " + " | ".join(["2 / 6"] * cells) + " |",
    ]
