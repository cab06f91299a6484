"""The tick benchmark's plumbing (bench/tick.py): what it wraps, what it reports; no timing
assertions."""

from drake_biped.bench import tick
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.control.qp import ParametricQp
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController


def test_the_profiler_times_each_piece_inside_ticks_and_restores_the_methods():
    solve, tick_method = ParametricQp.__dict__["solve"], QpController.__dict__["_tick"]
    scenario = tick.with_solver(load_scenario(DIAGRAMS / "stand.yaml"), "daqp")
    row = tick.tight_loop(scenario, 20)
    assert ParametricQp.__dict__["solve"] is solve
    assert QpController.__dict__["_tick"] is tick_method
    pieces = [row[f"{p}_us"] for p in tick.PIECES]
    assert all(p > 0 for p in pieces)
    assert row["bookkeeping_us"] > 0 and row["tick_median_us"] >= sum(pieces)


def test_closed_loop_reports_the_run_and_the_plant_share(tmp_path):
    scenario = tick.with_solver(load_scenario(DIAGRAMS / "zmp_walking.yaml"), "daqp")
    row = tick.closed_loop(scenario, 0.05, tmp_path)
    assert abs(row["sim_time_s"] - 0.05) < 1e-9
    assert row["plant_step_us"] > 0 and row["rest_of_loop_us"] > 0 and row["real_time_factor"] > 0
    assert row["qp_failures"] == 0 and row["fallbacks"] == 0 and not row["fell"]
    assert 0.0 <= row["off_core_fraction"] <= 1.0
    assert (tmp_path / "summary.json").exists()


def test_the_readme_section_is_replaced_between_its_markers():
    text = f"intro\n{tick.TIMING_BEGIN}\nold\n{tick.TIMING_END}\nrest\n"
    new = tick.replace_section(text, "new table\n")
    assert new == f"intro\n{tick.TIMING_BEGIN}\nnew table\n{tick.TIMING_END}\nrest\n"


def test_the_summary_gives_the_tail_of_the_ticks_that_kept_their_core():
    profiler = tick.TickProfiler()
    quiet = dict.fromkeys(tick.PIECES, 0.0) | {"tick": 3e-4, "switches": 0}
    profiler.ticks = [quiet] * 190 + [quiet | {"tick": 3e-3, "switches": 1}] * 10
    row = profiler.summary()
    assert row["tick_p99_us"] == 3000.0 and row["on_core_p99_us"] == 300.0
    assert row["off_core_fraction"] == 10 / 199  # the first tick left out
