"""OSQP's ticks of one closed-loop run, recorded and replayed: which ticks fail or land off the
exact optimum, and why.

    python diagrams/studies/osqp_ticks.py human_walking 3 [--variants project sigma_1e-8 ...]

Records every CLF-QP (7 variables: the torques u, then the slack delta) OSQP solves in the first
SECONDS of diagrams/STEM.yaml under the project's settings (each with the loop's own warm start),
and for each: OSQP's status (1 solved, 2 solved inaccurate, which Drake reports as found, 7 the
iteration limit), iterations, max |u - u_exact| against DAQP's active-set solution (exact to
rounding) and the rows active there. It then replays the recorded QPs under
osqp_closed_loop.py's VARIANTS (chained warm start, as the loop does) and gives each one's
failures, "solved inaccurate" solves, iterations, torque errors and the torque chatter of the
replayed sequence (analysis/compare.torque_chatter_rms, the exact solutions' beside it): the
open-loop picture of the closed loop's figures (osqp_closed_loop.py).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from collections import Counter

import numpy as np

from drake_biped.analysis.compare import torque_chatter_rms
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.bench.qp_backends import RecordedQp
from drake_biped.bench.tick import with_solver
from drake_biped.control import qp as qp_module
from drake_biped.control.qp import ParametricQp, equilibrate
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from osqp_closed_loop import SLACK_VARIANTS, VARIANTS  # noqa: E402

CLF_VARIABLES = 7  # u (6 torques) and delta: the CLF-QP of the stand, the walks, set B
PERIOD = 0.001  # the controller's tick [s], for the chatter's window


def record(stem: str, seconds: float) -> list[dict]:
    """Every OSQP CLF-QP solve of the run: the QP, the loop's guess, x, ok, status, iterations."""
    solves = []
    update, solve = ParametricQp.update, ParametricQp.solve

    def spy_update(self, H, f, A=None, lb=None, ub=None, A_eq=None, b_eq=None):
        n = self.num_vars
        self._recorded = RecordedQp(
            H.copy(),
            f.copy(),
            A.copy(),
            lb.copy(),
            ub.copy(),
            np.zeros((0, n)) if A_eq is None else A_eq.copy(),
            np.zeros(0) if b_eq is None else b_eq.copy(),
        )
        return update(self, H, f, A, lb, ub, A_eq, b_eq)

    def spy_solve(self, initial_guess=None):
        guess = np.array(self._guess if initial_guess is None else initial_guess)
        result = solve(self, initial_guess)
        if self.solver_name == "osqp" and self.num_vars == CLF_VARIABLES:
            solves.append(
                {
                    "qp": self._recorded,
                    "guess": guess,
                    "x": result.x.copy(),
                    "ok": result.ok,
                    "status": self.solver_status,
                    "iterations": result.iterations,
                }
            )
        return result

    scenario = with_solver(load_scenario(DIAGRAMS / f"{stem}.yaml"), "osqp")
    scenario = dataclasses.replace(scenario, duration=min(seconds, scenario.duration))
    ParametricQp.update, ParametricQp.solve = spy_update, spy_solve
    try:
        simulate(scenario, progress=False)
    finally:
        ParametricQp.update, ParametricQp.solve = update, solve
    exact = {}
    for s in solves:
        qp = s["qp"]
        daqp = exact.setdefault(qp.key(), ParametricQp(*qp.key(), solver="daqp", fallback=None))
        daqp.update(*qp.update_args())
        s["x_exact"] = daqp.solve(np.full(qp.key()[0], np.nan)).x  # cold: no active-set guess
    return solves


def active_rows(qp: RecordedQp, x: np.ndarray, tol: float = 1e-9) -> list[int]:
    """The rows of lb <= A x <= ub that hold with equality at x (relative to max(1, |bound|))."""
    Ax = qp.A @ x
    with np.errstate(invalid="ignore"):
        lower = np.isfinite(qp.lb) & (np.abs(Ax - qp.lb) <= tol * np.maximum(1.0, np.abs(qp.lb)))
        upper = np.isfinite(qp.ub) & (np.abs(Ax - qp.ub) <= tol * np.maximum(1.0, np.abs(qp.ub)))
    return [int(i) for i in np.flatnonzero(lower | upper)]


def clf_row_angle(qp: RecordedQp) -> tuple[float, float, float]:
    """In the scaled QP OSQP gets: cos between the CLF row (row 0) and delta >= 0 (row 1), the
    torques' share of the CLF row (the norm of its torque part) and the slack's scale d."""
    _, _, A_z, _, _, d = equilibrate(qp.H, qp.f, qp.A, qp.lb, qp.ub)
    return float(A_z[0] @ A_z[1]), float(np.linalg.norm(A_z[0, :-1])), float(d[-1])


def smallest_eigenvalues(solves: list[dict], count: int = 3) -> dict:
    """The scaled Hessian's `count` smallest eigenvalues, median over the ticks of each shape
    (rows: 14 single support, 20 double)."""
    by_rows = {}
    for s in solves:
        qp = s["qp"]
        H_z = equilibrate(qp.H, qp.f, qp.A, qp.lb, qp.ub)[0]
        by_rows.setdefault(len(qp.lb), []).append(np.linalg.eigvalsh(H_z)[:count])
    return {rows: np.median(values, axis=0) for rows, values in sorted(by_rows.items())}


def replay(solves: list[dict], options: dict) -> list[tuple]:
    """The recorded QPs solved again with `options` over SOLVER_DEFAULTS (the scaled QP), each
    warm-started from this variant's last good solution: (ok, status, iterations, x)."""
    programs, guesses, out = {}, {}, []
    for s in solves:
        key = s["qp"].key()  # single and double support: 14 and 20 rows
        program = programs.get(key)
        if program is None:
            program = programs[key] = ParametricQp(*key, "osqp", solver_options=options)
        program.update(*s["qp"].update_args())
        result = program.solve(guesses.get(key, s["guess"]))
        if result.ok:
            guesses[key] = result.x
        out.append((result.ok, program.solver_status, result.iterations, result.x))
    return out


def tick_table(solves: list[dict]) -> str:
    """The recorded run per OSQP status, and its failing ticks with their exact active rows."""
    errors = np.array(
        [np.max(np.abs(s["x"] - s["x_exact"])[:-1]) if s["ok"] else np.nan for s in solves]
    )
    status = np.array([s["status"] for s in solves])
    iterations = np.array([s["iterations"] for s in solves])
    lines = [
        "| OSQP status | ticks | iterations median | "
        "max abs(u - u_exact) median / p90 / max [N m] |",
        "|---|---|---|---|",
    ]
    for value in sorted(set(status)):
        where = status == value
        e = errors[where & np.isfinite(errors)]
        spread = (
            f"{np.median(e):.1e} / {np.percentile(e, 90):.1e} / {np.max(e):.1e}" if len(e) else "-"
        )
        lines.append(f"| {value} | {where.sum()} | {np.median(iterations[where]):g} | {spread} |")
    failed = [i for i, s in enumerate(solves) if not s["ok"]]
    lines.append(f"\nfailed ticks ({len(failed)}): {failed}")
    if failed:
        rows = Counter(tuple(active_rows(solves[i]["qp"], solves[i]["x_exact"])) for i in failed)
        angles = np.array([clf_row_angle(solves[i]["qp"]) for i in failed])
        lines.append(f"their exact active rows: {dict(rows)}")
        lines.append(
            "in the scaled QP there: cos(CLF row, delta >= 0) "
            f"{angles[:, 0].min():.5f} .. {angles[:, 0].max():.5f}, the torques' share of the "
            f"CLF row {angles[:, 1].min():.1e} .. {angles[:, 1].max():.1e}, the slack's scale "
            f"{np.median(angles[:, 2]):.1e}"
        )
    for rows, values in smallest_eigenvalues(solves).items():
        lines.append(f"scaled Hessian's smallest eigenvalues, {rows} rows (median): {values}")
    return "\n".join(lines)


def variant_table(solves: list[dict], names: list[str]) -> str:
    exact = np.array([s["x_exact"][:-1] for s in solves])
    lines = [
        "| variant | failures | inaccurate | iterations median / p99 | "
        "max abs(u - u_exact) median / p90 / max [N m] | torque chatter [N m] (exact) |",
        "|---|---|---|---|---|---|",
    ]
    t = PERIOD * np.arange(len(solves))
    reference = torque_chatter_rms(t, exact)
    for name in names:
        out = replay(solves, VARIANTS[name])
        ok = np.array([o[0] for o in out])
        u = np.array([o[3][:-1] if o[0] else e for o, e in zip(out, exact, strict=True)])
        e = np.max(np.abs(u - exact), axis=1)[ok]
        iterations = [o[2] for o in out]
        lines.append(
            f"| {name} | {np.sum(~ok)} | {sum(o[0] and o[1] == 2 for o in out)} | "
            f"{np.median(iterations):g} / {np.percentile(iterations, 99):g} | "
            f"{np.median(e):.1e} / {np.percentile(e, 90):.1e} / {np.max(e):.1e} | "
            f"{torque_chatter_rms(t, u):.4f} ({reference:.4f}) |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stem", help="diagrams/STEM.yaml")
    parser.add_argument("seconds", type=float)
    names = [name for name in VARIANTS if name not in SLACK_VARIANTS]  # settings only
    parser.add_argument("--variants", nargs="+", default=["project"], choices=names)
    args = parser.parse_args(argv)
    print(
        f"(1-minute load average {os.getloadavg()[0]:.1f}; "
        f"OSQP {qp_module.SOLVER_DEFAULTS['osqp']})"
    )
    solves = record(args.stem, args.seconds)
    print(tick_table(solves))
    print()
    print(variant_table(solves, args.variants))
    return 0


if __name__ == "__main__":
    sys.exit(main())
