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
    "rho_10": {"rho": 10.0},
    "adaptive_rho_off": {"adaptive_rho": 0},
    "alpha_1.8": {"alpha": 1.8},
    "polishing_off": {"polishing": 0},
    # ADMM's proximal term below the scaled Hessian's smallest eigenvalues (~1e-7..1e-4: the
    # double-support squeeze, the human walk's torques): polishing then succeeds in the human walk
    "sigma_1e-8": {"sigma": 1e-8},
    "sigma_1e-8_rho_10": {"sigma": 1e-8, "rho": 10.0},
    "eps_1e-7_sigma_1e-8": {"eps_abs": 1e-7, "eps_rel": 1e-7, "sigma": 1e-8},
    # (study only, `_slack_scaling`) the slack columns' scale d x 0.01
    "slack_0.01": {},
    "slack_0.01_sigma_1e-8": {"sigma": 1e-8},
}
# Variants that also scale the slack columns (Hessian diagonal above SLACK_DIAGONAL: the CLF
# slacks, p lambda_max^2 ~ 2e8) by SLACK_FACTOR beyond `equilibrate`: in the scaled QP the CLF
# row is then no longer nearly parallel to delta >= 0 (cos -0.9999 at the exact penalty's
# delta = 0), where OSQP's ADMM crawls to its iteration limit.
SLACK_VARIANTS = {"slack_0.01": 0.01, "slack_0.01_sigma_1e-8": 0.01}
SLACK_DIAGONAL = 1e6


class _SlackEquilibrator(qp_module._Equilibrator):
    """`equilibrate` with d times `factor` on the slack columns, the rows normalized again
    (numpy; the study's only)."""

    def __init__(self, n: int, m: int, factor: float):
        super().__init__(n, m)
        self.factor = factor

    def __call__(self, H, f, A, lb, ub):
        diagonal = np.diagonal(H)
        d = np.where(diagonal > 0, 1.0 / np.sqrt(np.abs(diagonal)), 1.0)
        d[diagonal > SLACK_DIAGONAL] *= self.factor
        A_z = A * d
        norms = np.sqrt(np.einsum("ij,ij->i", A_z, A_z))
        norms[norms == 0.0] = 1.0
        self.H[:], self.f[:], self.d[:] = H * np.outer(d, d), f * d, d
        self.A[:], self.lb[:], self.ub[:] = A_z / norms[:, None], lb / norms, ub / norms
        return self.scaled


def _slack_scaling(factor: float):
    """A ParametricQp.__init__ that gives each scaled OSQP program a _SlackEquilibrator."""
    init = qp_module.ParametricQp.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        if self.solver_name == "osqp" and self._equilibrate is not None:
            self._equilibrate = _SlackEquilibrator(self.num_vars, len(self._lb), factor)
            self._scaled = self._equilibrate.scaled

    return patched


COLUMNS = (
    "distance_m",
    "steps",
    "zmp_excursion_max_mm",
    "stance_slip_max_um",
    "rms_com_x_mm",
    "rms_swing_z_mm",
    "torque_chatter_rms_Nm",
)


def run(
    stem: str, duration: float, solver: str, options: dict, folder: Path, slack: float = 1.0
) -> dict:
    qp_module.SOLVER_DEFAULTS["osqp"] = {**PROJECT, **options}  # read when each QP is built
    init = qp_module.ParametricQp.__init__
    if slack != 1.0:
        qp_module.ParametricQp.__init__ = _slack_scaling(slack)
    try:
        scenario = with_solver(load_scenario(DIAGRAMS / f"{stem}.yaml"), solver)
        scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
        simulation = simulate(scenario, progress=False)
        save_record(scenario, simulation, folder, save_figures=False)
    finally:
        qp_module.SOLVER_DEFAULTS["osqp"] = PROJECT
        qp_module.ParametricQp.__init__ = init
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
            folder = args.output / f"{stem}_{solver}_{name}"
            result = run(stem, seconds, solver, options, folder, SLACK_VARIANTS.get(name, 1.0))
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
