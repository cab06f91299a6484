"""Benchmark: the unified QP's controller tick against the separate MPC + CLF-QP's, in the loop.

`bench_unified_qp` walks each scenario for a few seconds in the contact simulation (the same
diagram as a run, figures off) and reads the tick and QP-solve times the controllers record in
their diagnostics, and the real-time factor of the whole simulation. Timing lives here and in
apps/bench.py, never in tests.
"""

import dataclasses
from pathlib import Path

from drake_biped.run import simulate
from drake_biped.scenario import load_scenario

DIAGRAMS = Path(__file__).resolve().parent.parent / "diagrams"
# (label, scenario file): the separate controller first, the reference of the comparison.
UNIFIED_BENCH = (
    ("separate MPC + CLF-QP", DIAGRAMS / "zmp_walking.yaml"),
    ("unified QP", DIAGRAMS / "unified_qp.yaml"),
    ("unified QP, terminal constraints", DIAGRAMS / "unified_qp_terminal.yaml"),
)


def bench_unified_qp(
    duration: float = 5.0,
    output: Path = Path("results/bench"),
    scenarios: tuple[tuple[str, Path], ...] = UNIFIED_BENCH,
) -> list[dict]:
    """Tick and QP-solve median and p99 [us] and real-time factor of each controller.

    Args:
        duration: simulated seconds of each walk (from its start: double support, then the
            first steps) [s].
        output: each run's record goes to output/unified_bench_<scenario>/.
        scenarios: (label, scenario file) pairs; each with its own solver (Clarabel).

    Returns one dict per scenario: controller, scenario, solver, sim_time_s, tick_median_us,
    tick_p99_us, qp_solve_median_us, qp_solve_p99_us, real_time_factor, qp_failures, fell.
    """
    if not duration > 0:
        raise ValueError(f"duration must be positive [s], got {duration}")
    rows = []
    for label, path in scenarios:
        scenario = load_scenario(path)
        scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
        folder = Path(output) / f"unified_bench_{scenario.name}"
        s = simulate(scenario, folder, progress=False, save_figures=False).summary
        rows.append(
            {
                "controller": label,
                "scenario": scenario.name,
                "solver": s["solver"],
                "sim_time_s": s["sim_time_s"],
                "tick_median_us": s["tick_median_us"],
                "tick_p99_us": s["tick_p99_us"],
                "qp_solve_median_us": s["qp_solve_median_us"],
                "qp_solve_p99_us": s["qp_solve_p99_us"],
                "real_time_factor": s["real_time_factor"],
                "qp_failures": s["qp_failures"],
                "fell": s["fell"],
            }
        )
    return rows


if __name__ == "__main__":
    for row in bench_unified_qp():
        print(
            f"{row['controller']:>34}: tick median {row['tick_median_us']:6.0f} us, p99 "
            f"{row['tick_p99_us']:6.0f} us; QP {row['qp_solve_median_us']:5.0f} us; real-time "
            f"factor {row['real_time_factor']:.2f}; failures {row['qp_failures']}"
        )
