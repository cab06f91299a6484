"""Benchmarks of the controllers in the loop: tick and QP-solve times, real-time factor.

Each run is a scenario's own diagram simulated for a few seconds (figures off); the times are
those the controllers record in their diagnostics. `bench_solvers` runs each scenario with each
QP solver; `bench_unified_qp` puts the unified QP beside the separate MPC + CLF-QP. Timing lives
here and in apps/bench.py, never in tests.
"""

import dataclasses
from pathlib import Path

from drake_biped.control.qp import QP_SOLVERS
from drake_biped.run import run_scenario
from drake_biped.scenario import Scenario, load_scenario
from drake_biped.tasks.registry import task_name

DIAGRAMS = Path(__file__).resolve().parents[2] / "diagrams"
# the human-inspired RES-CLF-QP (tasks/human_walking.py) beside the ZMP half's
SOLVER_BENCH = (
    DIAGRAMS / "stand.yaml",
    DIAGRAMS / "zmp_walking.yaml",
    DIAGRAMS / "human_walking.yaml",
    DIAGRAMS / "nominal_clf_k_qp.yaml",  # the CLF-K-QP: human_walking's QP + the momentum CLF
)
# (label, scenario file): the separate controller first, the reference of the comparison.
UNIFIED_BENCH = (
    ("separate MPC + CLF-QP", DIAGRAMS / "zmp_walking.yaml"),
    ("unified QP", DIAGRAMS / "unified_qp.yaml"),
    ("unified QP, terminal constraints", DIAGRAMS / "unified_qp_terminal.yaml"),
)


def timing_row(label: str, scenario: Scenario, duration: float, folder: Path) -> dict:
    """Simulates the first `duration` s of `scenario` and returns its timing row."""
    scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
    s = run_scenario(scenario, folder, progress=False, save_figures=False).summary
    return {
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


def bench_solvers(
    paths=SOLVER_BENCH, duration: float = 5.0, output: Path = Path("results/bench")
) -> list[dict]:
    """Each scenario with each QP solver (the scenario's own settings otherwise)."""
    rows = []
    for path in paths:
        scenario = load_scenario(path)
        for solver in QP_SOLVERS:
            qp = dataclasses.replace(scenario.controller.qp, solver=solver)
            run = dataclasses.replace(
                scenario, controller=dataclasses.replace(scenario.controller, qp=qp)
            )
            folder = Path(output) / f"{scenario.name}_{solver}"
            rows.append(timing_row(task_name(scenario.task), run, duration, folder))
    return rows


def bench_unified_qp(
    duration: float = 5.0,
    output: Path = Path("results/bench"),
    scenarios: tuple[tuple[str, Path], ...] = UNIFIED_BENCH,
) -> list[dict]:
    """Tick and QP-solve median and p99 [us] and real-time factor of each controller.

    Args:
        duration: simulated seconds of each walk (from its start: double support, then the
            first steps) [s].
        output: each run's record goes to output/unified_<scenario file stem>/.
        scenarios: (label, scenario file) pairs; each with its own solver (Clarabel).

    Returns one dict per scenario: controller, scenario, solver, sim_time_s, tick_median_us,
    tick_p99_us, qp_solve_median_us, qp_solve_p99_us, real_time_factor, qp_failures, fell.
    """
    if not duration > 0:
        raise ValueError(f"duration must be positive [s], got {duration}")
    return [
        timing_row(label, load_scenario(path), duration, Path(output) / f"unified_{path.stem}")
        for label, path in scenarios
    ]


if __name__ == "__main__":
    for row in bench_unified_qp():
        print(
            f"{row['controller']:>34}: tick median {row['tick_median_us']:6.0f} us, p99 "
            f"{row['tick_p99_us']:6.0f} us; QP {row['qp_solve_median_us']:5.0f} us; real-time "
            f"factor {row['real_time_factor']:.2f}; failures {row['qp_failures']}"
        )
