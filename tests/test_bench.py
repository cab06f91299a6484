"""The benchmark plumbing (rows and keys); never timing assertions."""

from drake_biped.bench.controllers import SOLVER_BENCH, timing_row
from drake_biped.scenario import load_scenario


def test_timing_row_reports_the_run(tmp_path):
    row = timing_row("stand", load_scenario(SOLVER_BENCH[0]), 0.05, tmp_path)
    assert row["sim_time_s"] == 0.05
    for key in ("tick_median_us", "tick_p99_us", "qp_solve_median_us", "real_time_factor"):
        assert row[key] > 0, key
    assert row["qp_failures"] == 0 and not row["fell"]
