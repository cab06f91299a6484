"""OSQP in the closed loop under settings variants: the bench's five controllers (bench/tick.py
TICK_BENCH: standing, ZMP walk, unified QP, human-inspired and CLF-K-QP) with OSQP, each
variant's QP failures, ticks at OSQP's iteration limit (a failure, or a "solved inaccurate" that
Drake reports as found), the tick's QP-solve median and the walk against Clarabel's
(analysis/compare: distance, steps, output RMS, torque chatter).

    python diagrams/studies/osqp_closed_loop.py [--scale 0.3] [--variants project rho_1 ...]
        [--output results/studies/osqp_closed_loop]

A variant is a set of OSQP options over control/qp.py SOLVER_DEFAULTS["osqp"] (the QP scaled
by `equilibrate`, as every backend solves it). `--scale` shortens TICK_BENCH's simulated time
as `apps/bench.py --ticks --scale` does (0.3: standing 0.6 s, the walks 3 s each).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

import numpy as np

from drake_biped.analysis.compare import comparison_row, load_run
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.bench.tick import TICK_BENCH, with_solver
from drake_biped.control import qp as qp_module
from drake_biped.run import save_record, simulate
from drake_biped.scenario import load_scenario

PROJECT = dict(qp_module.SOLVER_DEFAULTS["osqp"])
# name -> OSQP options over SOLVER_DEFAULTS (OSQP 1.0 names).
VARIANTS = {
    "project": {},
    # the project's before its polishing settings (rho 1, delta 1e-9, polish_refine_iter 10)
    "default_polish": {"rho": 0.1, "delta": 1e-6, "polish_refine_iter": 3},
    "eps_1e-5": {"eps_abs": 1e-5, "eps_rel": 1e-5},
    "no_osqp_scaling": {"scaling": 0},  # the QP is scaled already
    "max_iter_10000": {"max_iter": 10000},
}
COLUMNS = (
    "distance_m",
    "steps",
    "zmp_excursion_max_mm",
    "stance_slip_max_um",
    "rms_com_x_mm",
    "rms_swing_z_mm",
    "torque_chatter_rms_Nm",
)


def run(stem: str, duration: float, solver: str, options: dict, folder: Path) -> dict:
    qp_module.SOLVER_DEFAULTS["osqp"] = {**PROJECT, **options}  # read when each QP is built
    try:
        scenario = with_solver(load_scenario(DIAGRAMS / f"{stem}.yaml"), solver)
        scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
        simulation = simulate(scenario, progress=False)
        save_record(scenario, simulation, folder, save_figures=False)
    finally:
        qp_module.SOLVER_DEFAULTS["osqp"] = PROJECT
    log = simulation.log
    limit = {**PROJECT, **options}["max_iter"] if solver == "osqp" else None
    ok = log.diagnostic("qp_ok")
    return {
        "ticks": len(ok),
        "failures": int(log.diagnostic("num_failures")[-1]),
        "at_limit": 0 if limit is None else int(np.sum(log.diagnostic("qp_iterations") >= limit)),
        "solve_us": 1e6 * float(np.median(log.diagnostic("qp_solve_time")[ok == 1.0])),
        "fell": bool(simulation.run["fell"]),
        "row": comparison_row(load_run(folder, f"{stem} {solver}")),
    }


def _cell(value) -> str:
    if value is None:
        return "-"
    return f"{value:.4g}" if isinstance(value, float | int) else str(value)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=0.3, help="TICK_BENCH's time x F")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--scenarios", nargs="+", default=[stem for _, stem, _ in TICK_BENCH])
    parser.add_argument("--output", type=Path, default=Path("results/studies/osqp_closed_loop"))
    args = parser.parse_args(argv)
    print(f"(1-minute load average {os.getloadavg()[0]:.1f} at the start)")
    header = (
        "| scenario | solver, variant | ticks | QP failures | at OSQP's limit | fell | "
        "solve median [us] | " + " | ".join(COLUMNS) + " |"
    )
    print(header + "\n|" + "---|" * (7 + len(COLUMNS)), flush=True)
    for _, stem, duration in TICK_BENCH:
        if stem not in args.scenarios:
            continue
        seconds = duration * args.scale
        cases = [("clarabel", "project", {})]
        cases += [("osqp", name, VARIANTS[name]) for name in args.variants]
        for solver, name, options in cases:
            result = run(stem, seconds, solver, options, args.output / f"{stem}_{solver}_{name}")
            row = result["row"]
            values = " | ".join(_cell(row.get(c)) for c in COLUMNS)
            print(
                f"| {stem} ({seconds:g} s) | {solver}, {name} | {result['ticks']} | "
                f"{result['failures']} | {result['at_limit']} | {result['fell']} | "
                f"{result['solve_us']:.0f} | {values} |",
                flush=True,
            )
    print(f"(1-minute load average {os.getloadavg()[0]:.1f} at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
