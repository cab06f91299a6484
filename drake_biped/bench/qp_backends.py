"""The controllers' QPs, recorded from a closed-loop run, solved by each candidate backend.

`record_qps` simulates a scenario and keeps a copy of every coefficient set its controller hands
`ParametricQp.update`; `compare_backends` solves each recorded QP with DAQP, quadprog, ProxSuite
and MathematicalProgram with Clarabel and OSQP, warm-started from the previous recorded tick
where the backend has a warm start, and reports each backend's failures, its largest
disagreement with Clarabel and its median and p99 wall time per solve. This is the measurement
behind the choice of the active-set backend (README "Timing"). quadprog and ProxSuite are not
dependencies of the project: a backend that is not installed is reported as such.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from drake_biped.control import qp as qp_module
from drake_biped.control.qp import ParametricQp, equilibrate


@dataclasses.dataclass
class RecordedQp:
    """One tick's QP: min 1/2 x'Hx + f'x, lb <= A x <= ub, A_eq x = b_eq (A_eq may be empty)."""

    H: np.ndarray
    f: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray

    def key(self) -> tuple[int, int, int]:
        return (len(self.f), len(self.lb), len(self.b_eq))

    def update_args(self) -> tuple:
        """The arguments of ParametricQp.update (A_eq, b_eq None without equality rows)."""
        A_eq, b_eq = (self.A_eq, self.b_eq) if len(self.b_eq) else (None, None)
        return self.H, self.f, self.A, self.lb, self.ub, A_eq, b_eq

    def objective(self, x) -> float:
        return float(0.5 * x @ self.H @ x + self.f @ x)

    def violation(self, x) -> float:
        """The largest constraint violation, relative to max(1, |bound|) (infinite bounds:
        none)."""
        Ax = self.A @ x
        worst = [0.0]
        with np.errstate(invalid="ignore"):
            below = np.maximum(self.lb - Ax, 0.0) / np.maximum(1.0, abs(self.lb))
            above = np.maximum(Ax - self.ub, 0.0) / np.maximum(1.0, abs(self.ub))
            worst += [np.max(below, initial=0), np.max(above, initial=0)]
        if len(self.b_eq):
            eq = abs(self.A_eq @ x - self.b_eq) / np.maximum(1.0, abs(self.b_eq))
            worst.append(np.max(eq))
        return float(np.nanmax(worst))


def record_qps(scenario, duration: float, every: int = 1) -> list[RecordedQp]:
    """Every `every`-th QP the controller of `scenario` solves in its first `duration` s."""
    from drake_biped.run import simulate

    recorded: list[RecordedQp] = []
    original = ParametricQp.update
    count = [0]

    def spy(self, H, f, A=None, lb=None, ub=None, A_eq=None, b_eq=None):
        if self.num_vars > 1 and count[0] % every == 0:
            n = self.num_vars
            recorded.append(
                RecordedQp(
                    H.copy(),
                    f.copy(),
                    np.zeros((0, n)) if A is None else A.copy(),
                    np.zeros(0) if lb is None else lb.copy(),
                    np.zeros(0) if ub is None else ub.copy(),
                    np.zeros((0, n)) if A_eq is None else A_eq.copy(),
                    np.zeros(0) if b_eq is None else b_eq.copy(),
                )
            )
        count[0] += 1
        return original(self, H, f, A, lb, ub, A_eq, b_eq)

    run = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
    ParametricQp.update = spy
    try:
        simulate(run, progress=False)
    finally:
        ParametricQp.update = original
    return recorded


def save_qps(path: Path, qps: list[RecordedQp]) -> None:
    """Writes recorded QPs to an .npz (one array per field and tick)."""
    arrays = {}
    for i, qp in enumerate(qps):
        for field in dataclasses.fields(RecordedQp):
            arrays[f"{i}_{field.name}"] = getattr(qp, field.name)
    np.savez_compressed(path, count=len(qps), **arrays)


def load_qps(path: Path) -> list[RecordedQp]:
    data = np.load(path)
    names = [f.name for f in dataclasses.fields(RecordedQp)]
    return [RecordedQp(*(data[f"{i}_{n}"] for n in names)) for i in range(int(data["count"]))]


def _quadprog(qp: RecordedQp, warm):
    """quadprog (Goldfarb-Idnani, dense; no warm start): C' x >= b, the first meq equalities;
    on the QP scaled as DAQP sees it (`equilibrate`)."""
    import quadprog

    A = np.vstack([qp.A_eq, qp.A])
    H, f, A, lb, ub, d = equilibrate(
        qp.H, qp.f, A, np.concatenate([qp.b_eq, qp.lb]), np.concatenate([qp.b_eq, qp.ub])
    )
    n_eq = len(qp.b_eq)
    finite_ub, finite_lb = np.isfinite(ub[n_eq:]), np.isfinite(lb[n_eq:])
    rows = [A[:n_eq], -A[n_eq:][finite_ub], A[n_eq:][finite_lb]]
    rhs = [lb[:n_eq], -ub[n_eq:][finite_ub], lb[n_eq:][finite_lb]]
    C, b = np.vstack(rows), np.concatenate(rhs)
    try:
        return d * quadprog.solve_qp(H, -f, C.T, b, n_eq)[0], True
    except ValueError:
        return np.full(len(qp.f), np.nan), False


class _ProxSuite:
    """ProxSuite's dense QP (proximal ALM; warm-started from the last primal-dual solution;
    it equilibrates the QP itself)."""

    def __init__(self):
        import proxsuite

        self.proxsuite = proxsuite
        self.solvers: dict = {}

    def __call__(self, qp: RecordedQp, warm):
        ps = self.proxsuite
        n, n_eq, n_in = len(qp.f), len(qp.b_eq), len(qp.lb)
        solver = self.solvers.get(qp.key())
        A_eq = qp.A_eq if n_eq else None
        b_eq = qp.b_eq if n_eq else None
        lb, ub = np.maximum(qp.lb, -1e20), np.minimum(qp.ub, 1e20)
        if solver is None:
            solver = ps.proxqp.dense.QP(n, n_eq, n_in)
            solver.settings.eps_abs = 1e-9
            solver.settings.initial_guess = ps.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            solver.init(qp.H, qp.f, A_eq, b_eq, qp.A, lb, ub)
            self.solvers[qp.key()] = solver
        else:
            solver.update(qp.H, qp.f, A_eq, b_eq, qp.A, lb, ub)
        solver.solve()
        ok = solver.results.info.status == ps.proxqp.QPSolverOutput.PROXQP_SOLVED
        return solver.results.x.copy(), ok


class _Parametric:
    """A ParametricQp backend of the project (one program per QP shape, as the controllers)."""

    def __init__(self, solver: str):
        self.solver = solver
        self.qps: dict = {}

    def __call__(self, qp: RecordedQp, warm):
        program = self.qps.get(qp.key())
        if program is None:
            program = ParametricQp(*qp.key(), solver=self.solver, fallback=None)
            self.qps[qp.key()] = program
        program.update(*qp.update_args())
        result = program.solve(warm)
        return result.x, result.ok


def backends() -> dict[str, object]:
    """The candidate backends that are installed: name -> solve(qp, warm) -> (x, ok)."""
    found: dict[str, object] = {}
    for name in qp_module.QP_SOLVERS:
        found[f"mp_{name}" if name in ("osqp", "clarabel") else name] = _Parametric(name)
    try:
        import quadprog  # noqa: F401

        found["quadprog"] = _quadprog
    except ImportError:
        pass
    try:
        found["proxsuite"] = _ProxSuite()
    except ImportError:
        pass
    return found


def compare_backends(qps: list[RecordedQp], repeats: int = 1) -> list[dict]:
    """Each backend on `qps` in order (warm start: the previous QP's solution when its shape is
    the same). Returns one row per backend: failures, largest |x - x_clarabel| relative to
    max(1, |x_clarabel|), median and p99 wall time of one solve [us]."""
    solved = {}
    rows = []
    for name, solve in backends().items():
        times, xs, failures = [], [], 0
        for _ in range(repeats):
            xs, last = [], {}
            for qp in qps:
                warm = last.get(qp.key())
                start = time.perf_counter()
                x, ok = solve(qp, warm)
                times.append(time.perf_counter() - start)
                failures += not ok
                xs.append(x)
                if ok:
                    last[qp.key()] = x
        solved[name] = xs
        rows.append(
            {
                "backend": name,
                "qps": len(qps),
                "failures": failures // repeats,
                "median_us": 1e6 * float(np.median(times)),
                "p99_us": 1e6 * float(np.percentile(times, 99)),
            }
        )
    reference = solved["mp_clarabel"]
    for row in rows:
        errors = [
            float(np.max(np.abs(x - r)) / max(1.0, float(np.max(np.abs(r)))))
            for x, r in zip(solved[row["backend"]], reference, strict=True)
            if np.all(np.isfinite(x)) and np.all(np.isfinite(r))
        ]
        row["max_rel_diff_vs_clarabel"] = max(errors) if errors else float("nan")
    return rows


SNAPSHOT_FILE = Path(__file__).resolve().parents[2] / "tests" / "data" / "qp_snapshots.npz"
# The snapshots tests/test_qp_backends.py solves: (scenario, simulated seconds), every 25th QP.
SNAPSHOT_RUNS = (("stand", 0.5), ("zmp_walking", 3.0), ("unified_qp", 2.0))


def record_snapshots(path: Path, every: int = 25) -> int:
    """Records SNAPSHOT_RUNS' QPs (controllers' and planner's) into `path`; returns the count."""
    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.scenario import load_scenario

    qps = []
    for name, duration in SNAPSHOT_RUNS:
        qps += record_qps(load_scenario(DIAGRAMS / f"{name}.yaml"), duration, every)
    save_qps(path, qps)
    return len(qps)


if __name__ == "__main__":  # python -m drake_biped.bench.qp_backends tests/data/qp_snapshots.npz
    import sys

    print(record_snapshots(Path(sys.argv[1])), "QPs recorded")
