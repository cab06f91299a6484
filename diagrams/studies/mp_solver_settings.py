"""MathematicalProgram's Clarabel and OSQP on the controllers' recorded QPs under settings
variants: failures, OSQP's "solved inaccurate" solves (Drake reports them as kSolutionFound),
iterations, accuracy and the wall time of one `ParametricQp.update` and `solve` (the tick's
update and solve pieces; the median over the QPs of each QP's median over the repeats).

    python diagrams/studies/mp_solver_settings.py clarabel [--shapes clf] [--repeats 5]
        [--record zmp_walking 3]
    python diagrams/studies/mp_solver_settings.py osqp [--shapes all] [--repeats 3]

The QPs are tests/data/qp_snapshots.npz (every 25th QP of the stand, the ZMP walk with its
planner and the unified QP), or with `--record STEM SECONDS` every QP of the first SECONDS of
diagrams/STEM.yaml, recorded here (bench/qp_backends.record_qps); `--shapes clf`: the
7-variable CLF-QPs only. Accuracy: the
objective's and the solution's distance from DAQP's active-set solution (exact to rounding;
|x - x_exact| is in N m, the torques along directions only the 1e-6 torque regularization
prices are loosely determined), the largest constraint violation (relative to max(1, |bound|))
and |x - x_clarabel| against the project's Clarabel (SOLVER_DEFAULTS, the CLF-QP's options).
Each variant is warm-started from its own solution of the previous QP of the same shape (the
closed loop's warm start is one tick old, these 25). The variants solve each QP in turn,
alternating their order, so they share the machine's load; the times are medians.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from drake_biped.bench.qp_backends import SNAPSHOT_FILE, load_qps, record_qps
from drake_biped.control.qp import ParametricQp

NO_REFINEMENT = {"iterative_refinement_enable": 0}  # the CLF-QP's (clf_qp.solver_options)
# label -> (scaled, options over SOLVER_DEFAULTS; a scaled Clarabel's own scaling off:
# qp.CLARABEL_SCALED); the first is the project's.
CLARABEL = {
    "unscaled, Clarabel's scaling (project)": (False, NO_REFINEMENT),
    # The project's program under settings that might cut Clarabel's setup or iterations: the
    # first two solve to the same bits, none saves time beyond the noise (README "Timing",
    # "Clarabel's tick through MathematicalProgram")
    "unscaled, presolve off": (False, {**NO_REFINEMENT, "presolve_enable": 0}),
    "unscaled, no dynamic regularization": (
        False,
        {**NO_REFINEMENT, "dynamic_regularization_enable": 0},
    ),
    "unscaled, one equilibration pass": (False, {**NO_REFINEMENT, "equilibrate_max_iter": 1}),
    "unscaled, no static regularization": (
        False,
        {**NO_REFINEMENT, "static_regularization_enable": 0},
    ),
    "unscaled, max_iter 0 (the fixed cost)": (False, {**NO_REFINEMENT, "max_iter": 0}),
    "scaled (opt-in: scale=True, Clarabel's scaling off)": (True, NO_REFINEMENT),
    "scaled + Clarabel's scaling": (True, {**NO_REFINEMENT, "equilibrate_enable": 1}),
    "scaled, refinement on": (True, {}),
    # Clarabel's presolve drops rows with infinite bounds, and Drake passes none: off, the
    # same solutions bit for bit, and no time saved beyond the noise (+-10 us)
    "scaled, presolve off": (True, {**NO_REFINEMENT, "presolve_enable": 0}),
    "scaled, no static regularization": (
        True,
        {**NO_REFINEMENT, "static_regularization_enable": 0},
    ),
    "scaled, max_step_fraction 0.995": (True, {**NO_REFINEMENT, "max_step_fraction": 0.995}),
    "scaled, max_iter 0 (the fixed cost: Drake's conversion, Clarabel's setup)": (
        True,
        {**NO_REFINEMENT, "max_iter": 0},
    ),
    "scaled, tolerances 1e-7": (
        True,
        {**NO_REFINEMENT, "tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7},
    ),
}
_DEFAULT_POLISH = {"rho": 0.1, "delta": 1e-6, "polish_refine_iter": 3}  # OSQP's own
OSQP = {
    "scaled (project)": (True, {}),
    "unscaled, OSQP's polishing (before)": (False, _DEFAULT_POLISH),
    "scaled, OSQP's polishing": (True, _DEFAULT_POLISH),
    "scaled, no OSQP scaling": (True, {"scaling": 0}),
    "scaled, max_iter 10000": (True, {"max_iter": 10000}),
    "scaled, adaptive rho interval auto": (True, {"adaptive_rho_interval": 0}),
    "scaled, eps 1e-5": (True, {"eps_abs": 1e-5, "eps_rel": 1e-5}),
    "scaled, eps 1e-7": (True, {"eps_abs": 1e-7, "eps_rel": 1e-7}),
    "scaled, check_termination 5": (True, {"check_termination": 5}),
}


def _solve_all(qps, solver: str, variants: dict, repeats: int) -> dict[str, list[dict]]:
    exact, clarabel = [], {}
    for qp in qps:
        daqp = ParametricQp(*qp.key(), solver="daqp", fallback=None)
        daqp.update(*qp.update_args())
        exact.append(daqp.solve(np.full(qp.key()[0], np.nan)).x)  # cold: no active-set guess
    programs = {label: {} for label in variants}
    warm = {label: {} for label in variants}
    rows = {label: [] for label in variants}
    labels = list(variants)
    for i, (qp, x_exact) in enumerate(zip(qps, exact, strict=True)):
        reference = clarabel.get(qp.key())
        if reference is None:
            reference = clarabel[qp.key()] = ParametricQp(
                *qp.key(), solver="clarabel", solver_options=NO_REFINEMENT
            )
        reference.update(*qp.update_args())
        x_clarabel = reference.solve().x
        for label, (scaled, options) in variants.items():
            program = programs[label].get(qp.key())
            if program is None:
                program = programs[label][qp.key()] = ParametricQp(
                    *qp.key(), solver=solver, solver_options=options, fallback=None, scale=scaled
                )
        times = {label: [] for label in variants}
        results = {}
        for r in range(repeats):
            for label in labels if (i + r) % 2 == 0 else labels[::-1]:
                program, guess = programs[label][qp.key()], warm[label].get(qp.key())
                start = time.perf_counter()
                program.update(*qp.update_args())
                result = program.solve(guess)
                times[label].append(time.perf_counter() - start)
                results[label] = result, program.solver_status
        J_exact = qp.objective(x_exact)
        for label in variants:
            result, status = results[label]
            if result.ok:
                warm[label][qp.key()] = result.x
            x = result.x
            rows[label].append(
                {
                    "ok": result.ok,
                    "inaccurate": solver == "osqp" and result.ok and status == 2,
                    "iterations": result.iterations,
                    "wall": float(np.median(times[label])),
                    "dJ": abs(qp.objective(x) - J_exact) / max(1.0, abs(J_exact)),
                    "violation": qp.violation(x),
                    "dx_exact": float(np.max(np.abs(x - x_exact))),
                    "dx_clarabel": float(np.max(np.abs(x - x_clarabel))),
                }
            )
    return rows


def table(rows: dict[str, list[dict]]) -> str:
    lines = [
        "| variant | QPs | failures | inaccurate | iterations median / max | update + solve [us] | "
        "objective vs exact, max rel. | violation max | abs(x - x_exact) median / max | "
        "abs(x - x_clarabel) max |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, solved in rows.items():
        good = [r for r in solved if r["ok"]]

        def worst(key, good=good):
            return max((r[key] for r in good), default=float("nan"))

        iterations = [r["iterations"] for r in solved]
        lines.append(
            f"| {label} | {len(solved)} | {sum(not r['ok'] for r in solved)} | "
            f"{sum(r['inaccurate'] for r in solved)} | "
            f"{np.median(iterations):g} / {max(iterations)} | "
            f"{1e6 * np.median([r['wall'] for r in solved]):.0f} | {worst('dJ'):.1e} | "
            f"{worst('violation'):.1e} | "
            f"{np.median([r['dx_exact'] for r in good]):.1e} / {worst('dx_exact'):.1e} | "
            f"{worst('dx_clarabel'):.1e} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("solver", choices=("clarabel", "osqp"))
    parser.add_argument("--shapes", choices=("clf", "all"), default="all")
    parser.add_argument("--repeats", type=int, default=3, help="solves of each QP per variant")
    parser.add_argument("--record", nargs=2, metavar=("STEM", "SECONDS"))
    args = parser.parse_args(argv)
    if args.record:
        from drake_biped.bench.controllers import DIAGRAMS
        from drake_biped.scenario import load_scenario

        stem, seconds = args.record
        qps = record_qps(load_scenario(DIAGRAMS / f"{stem}.yaml"), float(seconds))
    else:
        qps = load_qps(SNAPSHOT_FILE)
    if args.shapes == "clf":
        qps = [qp for qp in qps if qp.key()[0] == 7]
    variants = CLARABEL if args.solver == "clarabel" else OSQP
    load = os.getloadavg()[0]
    print(table(_solve_all(qps, args.solver, variants, args.repeats)))
    print(f"\n(1-minute load average {load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
