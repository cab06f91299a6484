"""A quadratic program built once and re-solved with new coefficients every tick.

Every controller and planner of the project solves a QP of fixed structure

    min_x  1/2 x' H x + f' x
    s.t.   lb <= A x <= ub
           A_eq x = b_eq

whose numbers change every tick. Building a MathematicalProgram costs more than solving it, so
`ParametricQp` builds the program once and only calls `UpdateCoefficients` on its three bindings
(Drake's own advice; see DRAKE_NOTES "QPs through MathematicalProgram"). The last solution is
passed as the initial guess, which warm-starts OSQP's primal iterate.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import numpy as np
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolutionResult,
    SolverOptions,
)

QP_SOLVERS: tuple[str, ...] = ("osqp", "clarabel")


class QpDimensionError(ValueError):
    """A coefficient matrix does not have the shape the program was built for."""


@dataclasses.dataclass
class QpResult:
    """The outcome of one solve.

    Attributes:
        x: the solution (NaN-free only when `ok`).
        ok: True when the solver reports an optimal solution.
        status: the solver's SolutionResult name, e.g. "kSolutionFound", "kInfeasibleConstraints".
        solve_time: the solver's own time [s] (excludes Drake's setup).
        wall_time: the wall time of the whole `solve` call [s].
        iterations: the solver's iteration count.
    """

    x: np.ndarray
    ok: bool
    status: str
    solve_time: float
    wall_time: float
    iterations: int


# The project's options of each solver, over the solver's own defaults. OSQP 1.0 option names
# (DRAKE_NOTES); tighter than the defaults, which leave N m errors.
SOLVER_DEFAULTS: dict[str, dict[str, int | float]] = {
    "osqp": {
        "eps_abs": 1e-6,
        "eps_rel": 1e-6,
        "max_iter": 4000,
        "polishing": 1,
        "warm_starting": 1,
        "adaptive_rho_interval": 25,
    },
    "clarabel": {},
}


def option_value(value: bool | int | float | str) -> int | float | str:
    """A solver option's value as Drake's solvers expect it: a yes/no option is an int.

    Drake stores each option as a double, an int or a string, and OSQP and Clarabel read their
    integer and yes/no options as ints. A Python bool does not bind the same way everywhere:
    drake 1.51 stores False as the int 0, drake 1.58 as the double 0.0, which fails every
    solve with "Expected an integer value for option ...". Converting here keeps callers'
    True/False working on every Drake.
    """
    return int(value) if isinstance(value, bool) else value


def make_solver(name: str, extra_options: dict | None = None):
    """Returns (solver, options) for `name` in QP_SOLVERS; raises ValueError naming the choices.

    Args:
        name: the solver.
        extra_options: options of that solver (its own names), over SOLVER_DEFAULTS.
    """
    if name == "osqp":
        solver = OsqpSolver()
    elif name == "clarabel":
        solver = ClarabelSolver()
    else:
        raise ValueError(f"unknown QP solver {name!r}: choose one of {', '.join(QP_SOLVERS)}")
    if not solver.available():
        raise RuntimeError(f"the QP solver {name!r} is not available in this build of Drake")
    options = SolverOptions()
    for key, value in {**SOLVER_DEFAULTS[name], **(extra_options or {})}.items():
        options.SetOption(solver.solver_id(), key, option_value(value))
    return solver, options


@functools.cache
def _status_name(status: SolutionResult) -> str:
    return status.name  # a pybind enum's name costs a microsecond: once per status


class ParametricQp:
    """min 1/2 x'Hx + f'x  s.t.  lb <= A x <= ub,  A_eq x = b_eq; structure fixed, numbers not.

    Args:
        num_vars: the number of decision variables.
        num_ineq: the number of rows of A (two-sided; use +-inf for one-sided rows).
        num_eq: the number of rows of A_eq (0 for none).
        solver: "osqp" or "clarabel".
        name: a prefix for the decision variables' names (for debugging).
        solver_options: extra options of that solver (its own names), over SOLVER_DEFAULTS;
            a True/False is passed as 1/0 (`option_value`).
    """

    def __init__(
        self,
        num_vars: int,
        num_ineq: int,
        num_eq: int,
        solver: str = "clarabel",
        name: str = "x",
        solver_options: dict | None = None,
    ):
        if num_vars <= 0:
            raise QpDimensionError(f"a QP needs at least one variable, got num_vars={num_vars}")
        self.num_vars, self.num_ineq, self.num_eq = num_vars, num_ineq, num_eq
        self.solver_name = solver
        self._solver, self._options = make_solver(solver, solver_options)
        self.prog = MathematicalProgram()
        self.x = self.prog.NewContinuousVariables(num_vars, name)
        self._cost = self.prog.AddQuadraticCost(
            np.eye(num_vars), np.zeros(num_vars), self.x, is_convex=True
        )
        self._ineq = None
        if num_ineq > 0:
            self._ineq = self.prog.AddLinearConstraint(
                np.zeros((num_ineq, num_vars)),
                np.full(num_ineq, -np.inf),
                np.full(num_ineq, np.inf),
                self.x,
            )
        self._eq = None
        if num_eq > 0:
            self._eq = self.prog.AddLinearEqualityConstraint(
                np.zeros((num_eq, num_vars)), np.zeros(num_eq), self.x
            )
        self._guess = np.zeros(num_vars)
        self._shapes_checked = False

    def _check(self, label: str, value: np.ndarray, shape: tuple[int, ...]) -> None:
        if value.shape != shape:
            raise QpDimensionError(f"{label} has shape {value.shape}, the QP expects {shape}")

    def update(
        self,
        H: np.ndarray,
        f: np.ndarray,
        A: np.ndarray | None = None,
        lb: np.ndarray | None = None,
        ub: np.ndarray | None = None,
        A_eq: np.ndarray | None = None,
        b_eq: np.ndarray | None = None,
    ) -> None:
        """Replaces the coefficients in place (no new bindings). H must be symmetric PSD."""
        n = self.num_vars
        if not self._shapes_checked:  # a caller's shapes do not change from tick to tick
            self._check("H", H, (n, n))
            self._check("f", f, (n,))
            if self._ineq is not None:
                self._check("A", A, (self.num_ineq, n))
                self._check("lb", lb, (self.num_ineq,))
                self._check("ub", ub, (self.num_ineq,))
            if self._eq is not None:
                self._check("A_eq", A_eq, (self.num_eq, n))
                self._check("b_eq", b_eq, (self.num_eq,))
            self._shapes_checked = True
        self._cost.evaluator().UpdateCoefficients(H, f, 0.0, is_convex=True)
        if self._ineq is not None:
            self._ineq.evaluator().UpdateCoefficients(A, lb, ub)
        if self._eq is not None:
            self._eq.evaluator().UpdateCoefficients(A_eq, b_eq)

    def solve(self, initial_guess: np.ndarray | None = None) -> QpResult:
        """Solves with the current coefficients.

        Args:
            initial_guess: the warm start; a system passes the one it keeps in its Context.
                Without it, the last good solution of this program is used.
        """
        guess = self._guess if initial_guess is None else initial_guess
        if self.solver_name == "clarabel":
            guess = None  # Drake's Clarabel ignores an initial guess: not even converted
        start = time.perf_counter()
        result = self._solver.Solve(self.prog, guess, self._options)
        wall = time.perf_counter() - start
        status = result.get_solution_result()
        x = result.get_x_val()  # the program's only variables are self.x, in order
        # A NaN or inf anywhere makes the sum non-finite (cheaper than np.all(np.isfinite)).
        ok = status == SolutionResult.kSolutionFound and math.isfinite(float(x.sum()))
        details = result.get_solver_details()
        iterations = int(getattr(details, "iter", getattr(details, "iterations", -1)))
        if ok:
            self._guess = x
        return QpResult(
            x=x,
            ok=ok,
            status=_status_name(status),
            solve_time=float(details.solve_time),
            wall_time=wall,
            iterations=iterations,
        )
