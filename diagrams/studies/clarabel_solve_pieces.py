"""The pieces around MathematicalProgram's Clarabel solve of a recorded CLF-QP, each timed right
after a Solve (as in the tick, where Clarabel's work has pushed the Python around it out of
cache), the variants interleaved in one process.

    python diagrams/studies/clarabel_solve_pieces.py [--rounds 300]

On one of tests/data/qp_snapshots.npz's single-support CLF-QPs (7 variables, 14 rows) with the
project's Clarabel (ParametricQp, its CLF-QP options): a bare Solve, one with the options kept
by the program instead of passed, then Solve and get_x_val followed by each piece
`ParametricQp.solve` adds (the finite check as np.add.reduce, as the sum of the vector's
list, as the compiled kernel; the solver details), each binding's UpdateCoefficients from C-
and Fortran-ordered arrays, and `ParametricQp.update` and `solve` whole. Prints per variant
the median and 10th percentile [us] over `--rounds` blocks of 10 calls, with the 1-minute load
average.
"""

import argparse
import math
import os
import sys
import time

import numpy as np

from drake_biped.bench.qp_backends import SNAPSHOT_FILE, load_qps
from drake_biped.control import tick_kernels
from drake_biped.control.qp import ParametricQp

OPTIONS = {"iterative_refinement_enable": 0}  # the CLF-QP's (clf_qp.solver_options)


def interleaved(variants: dict, rounds: int, block: int = 10) -> dict[str, tuple[float, float]]:
    """Each variant's (median, 10th percentile) [us]: blocks of `block` calls, the variants in
    turn, their order reversed every other round."""
    names, times = list(variants), {name: [] for name in variants}
    for r in range(rounds):
        for name in names if r % 2 == 0 else names[::-1]:
            call = variants[name]
            for _ in range(block):
                start = time.perf_counter()
                call()
                times[name].append(time.perf_counter() - start)
    return {n: (1e6 * np.median(t), 1e6 * np.percentile(t, 10)) for n, t in times.items()}


def variants() -> dict:
    qp = next(q for q in load_qps(SNAPSHOT_FILE) if q.key() == (7, 14, 0))
    program = ParametricQp(*qp.key(), "clarabel", solver_options=OPTIONS)
    kept = ParametricQp(*qp.key(), "clarabel", solver_options=OPTIONS)
    kept.prog.SetSolverOptions(kept._options)
    for p in (program, kept):
        p.update(*qp.update_args())
    solver, prog, options = program._solver, program.prog, program._options
    H, f, A, lb, ub = qp.H, qp.f, qp.A, qp.lb, qp.ub
    H_F, A_F = np.asfortranarray(H), np.asfortranarray(A)
    tick_kernels.all_finite(H[0])  # compiled before the clock

    def then(piece):
        def call():
            result = solver.Solve(prog, None, options)
            piece(result, result.get_x_val())

        return call

    return {
        "Solve": lambda: solver.Solve(prog, None, options),
        "Solve, options kept by the program": lambda: kept._solver.Solve(kept.prog, None, None),
        "Solve, get_x_val": then(lambda result, x: None),
        "+ np.add.reduce finite check": then(lambda r, x: math.isfinite(np.add.reduce(x))),
        "+ sum of the list finite check": then(lambda r, x: math.isfinite(sum(x.tolist()))),
        "+ compiled finite check": then(lambda r, x: tick_kernels.all_finite(x)),
        "+ get_solver_details": then(lambda result, x: result.get_solver_details()),
        "cost UpdateCoefficients, C order": lambda: program._cost.UpdateCoefficients(
            H, f, 0.0, True
        ),
        "cost UpdateCoefficients, F order": lambda: program._cost.UpdateCoefficients(
            H_F, f, 0.0, True
        ),
        "rows UpdateCoefficients, C order": lambda: program._ineq.UpdateCoefficients(A, lb, ub),
        "rows UpdateCoefficients, F order": lambda: program._ineq.UpdateCoefficients(A_F, lb, ub),
        "ParametricQp.update": lambda: program.update(H, f, A, lb, ub),
        "ParametricQp.solve": program.solve,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=300)
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    rows = interleaved(variants(), args.rounds)
    print("| variant | median [us] | p10 [us] |\n|---|---|---|")
    for name, (median, p10) in rows.items():
        print(f"| {name} | {median:.1f} | {p10:.1f} |")
    print(f"\n(1-minute load average {load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
