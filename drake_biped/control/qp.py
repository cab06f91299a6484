"""A quadratic program built once and re-solved with new coefficients every tick.

Every controller and planner of the project solves a QP of fixed structure

    min_x  1/2 x' H x + f' x
    s.t.   lb <= A x <= ub
           A_eq x = b_eq

whose numbers change every tick. Two kinds of backend solve it:

- "daqp": DAQP, a dual active-set method for small dense QPs, called directly on the arrays
  (no MathematicalProgram). The last solution (the controller keeps it in its Context) is its
  primal start, from which DAQP takes the last tick's active set. DAQP sees the QP scaled
  (`equilibrate`): the CLF-QP's Hessian spans 2e-6 (torque regularization) to 4e8 (the CLF
  slack), and unscaled DAQP hit its iteration limit on many of the walks' recorded QPs;
  scaled, it solves each of them in a few iterations (tests/test_qp_backends.py). A solve that
  fails is solved again by the fallback (Clarabel through MathematicalProgram), counted in
  `num_fallbacks` and flagged in the result. The project's default (README "Timing": why).
- "clarabel", "osqp": MathematicalProgram, built once; every tick only `UpdateCoefficients` on
  its three bindings (Drake's own advice; see DRAKE_NOTES "QPs through MathematicalProgram").
  OSQP's program is the QP scaled as DAQP sees it, in z = x / d: it solves every recorded QP,
  where it failed 13 unscaled (diagrams/studies/mp_solver_settings.py, osqp_closed_loop.py).
  Clarabel keeps its own scaling by default: scaled (`scale=True`, opt-in) it takes 11
  iterations (median) where it takes 13 and lands closer to the exact optimum, but the walks'
  micrometre figures move beyond the issue's 1 % (README "Clarabel and OSQP on the scaled QP").
  The last solution is passed as the initial guess, which warm-starts OSQP's primal iterate
  (Drake's Clarabel takes none).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import daqp
import numpy as np
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolutionResult,
    SolverOptions,
)

from drake_biped.control import compiled
from drake_biped.control.tick_kernels import all_finite  # the controller's compiled check

QP_SOLVERS: tuple[str, ...] = ("daqp", "osqp", "clarabel")
MATHEMATICAL_PROGRAM_SOLVERS: tuple[str, ...] = ("osqp", "clarabel")
DEFAULT_QP_SOLVER = "daqp"
# DAQP's sense flags: an equality row is active and immutable (1 | 4).
_DAQP_EQUALITY = 5
_FOUND = SolutionResult.kSolutionFound.name
# A MathematicalProgram solver's details: the names of its own status and its iteration count.
_DETAILS = {"osqp": ("status_val", "iter"), "clarabel": ("status", "iterations")}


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
        fallback: True when the primary backend failed and the fallback solved this tick
            (`ok` is then the fallback's).
    """

    x: np.ndarray
    ok: bool
    status: str
    solve_time: float
    wall_time: float
    iterations: int
    fallback: bool = False


# The project's options of each solver, over the solver's own defaults. OSQP 1.0 option names
# (DRAKE_NOTES); tighter than the defaults, which leave N m errors. (A Clarabel given the QP
# scaled, `scale=True`, has its own scaling off: CLARABEL_SCALED.)
SOLVER_DEFAULTS: dict[str, dict[str, int | float]] = {
    "osqp": {
        "eps_abs": 1e-6,
        "eps_rel": 1e-6,
        "max_iter": 4000,
        "polishing": 1,
        "warm_starting": 1,
        "adaptive_rho_interval": 25,
        # Polishing that resolves the torque directions only the 1e-6 regularization prices:
        # its regularization (delta, 1e-6 by default) below their curvature, more refinement
        # steps, and rho 1 (0.1): fewer failures and "solved inaccurate" solves, closer to the
        # exact optimum (diagrams/studies/osqp_closed_loop.py, mp_solver_settings.py osqp).
        "rho": 1.0,
        "delta": 1e-9,
        "polish_refine_iter": 10,
    },
    "clarabel": {},
    "daqp": {},  # DAQP's own settings (daqp.Model().settings)
}
CLARABEL_SCALED = {"equilibrate_enable": 0}  # over SOLVER_DEFAULTS, for the scaled QP
# Whether a backend solves the QP scaled (`equilibrate`) when its caller does not say.
DEFAULT_SCALE = {"daqp": True, "osqp": True, "clarabel": False}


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
    """Returns (solver, options) for `name` in MATHEMATICAL_PROGRAM_SOLVERS; raises ValueError
    naming the choices.

    Args:
        name: the solver.
        extra_options: options of that solver (its own names), over SOLVER_DEFAULTS.
    """
    if name not in MATHEMATICAL_PROGRAM_SOLVERS:
        raise ValueError(
            f"unknown QP solver {name!r}: choose one of {', '.join(MATHEMATICAL_PROGRAM_SOLVERS)}"
        )
    if name == "osqp":
        solver = OsqpSolver()
    else:
        solver = ClarabelSolver()
    if not solver.available():
        raise RuntimeError(f"the QP solver {name!r} is not available in this build of Drake")
    options = SolverOptions()
    for key, value in {**SOLVER_DEFAULTS[name], **(extra_options or {})}.items():
        options.SetOption(solver.solver_id(), key, option_value(value))
    return solver, options


def equilibrate(
    H: np.ndarray, f: np.ndarray, A: np.ndarray, lb: np.ndarray, ub: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The same QP in x = d * z with unit Hessian diagonal and unit-norm rows.

    Returns (H_z, f_z, A_z, lb_z, ub_z, d) with d = diag(H)^-1/2 (1 where diag(H) <= 0),
    H_z = D H D, f_z = D f and each row of A D (and its bounds) divided by its norm.
    """
    diag = np.diagonal(H)
    d = np.ones(len(f))
    np.divide(1.0, np.sqrt(diag, where=diag > 0, out=np.ones(len(f))), out=d, where=diag > 0)
    A_z = A * d
    norms = np.sqrt(np.einsum("ij,ij->i", A_z, A_z))
    norms[norms == 0.0] = 1.0
    A_z /= norms[:, None]
    return H * np.outer(d, d), f * d, A_z, lb / norms, ub / norms, d


class _Equilibrator:
    """`equilibrate` into arrays kept from tick to tick, in one compiled call
    (compiled.equilibrate)."""

    def __init__(self, n: int, m: int):
        self.H, self.f, self.d = np.zeros((n, n)), np.zeros(n), np.ones(n)
        self.A, self.lb, self.ub = np.zeros((m, n)), np.zeros(m), np.zeros(m)
        self.scaled = (self.H, self.f, self.A, self.lb, self.ub, self.d)

    def __call__(self, H, f, A, lb, ub):
        compiled.equilibrate(H, f, A, lb, ub, *self.scaled)
        return self.scaled


@functools.cache
def _status_name(status: SolutionResult) -> str:
    return status.name  # a pybind enum's name costs a microsecond: once per status


class ParametricQp:
    """min 1/2 x'Hx + f'x  s.t.  lb <= A x <= ub,  A_eq x = b_eq; structure fixed, numbers not.

    Args:
        num_vars: the number of decision variables.
        num_ineq: the number of rows of A (two-sided; use +-inf for one-sided rows).
        num_eq: the number of rows of A_eq (0 for none).
        solver: one of QP_SOLVERS ("daqp", "osqp", "clarabel").
        name: a prefix for the decision variables' names (for debugging).
        solver_options: extra options of that solver (its own names), over SOLVER_DEFAULTS;
            a True/False is passed as 1/0 (`option_value`). DAQP's are its settings
            (e.g. iter_limit, primal_tol).
        fallback: for "daqp", the MathematicalProgram solver that re-solves a tick DAQP fails
            (None: no fallback); built on the first failure.
        scale: solve the QP scaled (`equilibrate`); None: the solver's DEFAULT_SCALE (DAQP and
            OSQP scaled, Clarabel with its own scaling). False hands the solver the caller's
            numbers (unscaled, DAQP hits its iteration limit on many recorded QPs); a scaled
            Clarabel has its own scaling off (CLARABEL_SCALED, unless solver_options say).

    Attributes:
        solver_status: the last MathematicalProgram solve's own status (OSQP's status_val,
            e.g. 2, "solved inaccurate", which Drake reports as kSolutionFound; Clarabel's
            status): None before the first solve, and always for DAQP.
    """

    def __init__(
        self,
        num_vars: int,
        num_ineq: int,
        num_eq: int,
        solver: str = DEFAULT_QP_SOLVER,
        name: str = "x",
        solver_options: dict | None = None,
        fallback: str | None = "clarabel",
        scale: bool | None = None,
    ):
        if num_vars <= 0:
            raise QpDimensionError(f"a QP needs at least one variable, got num_vars={num_vars}")
        if solver not in QP_SOLVERS:
            raise ValueError(f"unknown QP solver {solver!r}: choose one of {', '.join(QP_SOLVERS)}")
        self.num_vars, self.num_ineq, self.num_eq = num_vars, num_ineq, num_eq
        self.solver_name = solver
        self.num_fallbacks = 0
        self._guess = np.zeros(num_vars)
        self._shapes_checked = False
        self._name = name
        # [A; A_eq] and [lb; b_eq], [ub; b_eq] are filled in place, then scaled (`equilibrate`)
        # into kept arrays where the QP is solved scaled.
        if scale is None:
            scale = DEFAULT_SCALE[solver]
        m = num_ineq + num_eq
        self._A = np.zeros((m, num_vars))
        self._ub = np.zeros(m)
        self._lb = np.zeros(m)
        self._H = self._f = None
        self._equilibrate = _Equilibrator(num_vars, m) if scale else None
        self._scaled = self._equilibrate.scaled if scale else None
        self.solver_status = None  # a MathematicalProgram solve's own status (`solve` sets it)
        # A MathematicalProgram's update hands the caller's arrays straight to its bindings
        # where nothing is scaled or stacked (Clarabel by default): no copies, no views.
        self._direct = solver != "daqp" and not scale and not num_eq
        if solver == "daqp":
            self._daqp_settings = {**SOLVER_DEFAULTS["daqp"], **(solver_options or {})}
            self._fallback_name = fallback
            self._fallback: ParametricQp | None = None
            self._sense = np.zeros(m, dtype=np.int32)
            self._sense[num_ineq:] = _DAQP_EQUALITY  # equality rows
            # DAQP's C function from compiled code (its default settings; others: daqp.solve)
            self._daqp = (
                compiled.DaqpCall(num_vars, m)
                if compiled.HAVE_DAQP and not self._daqp_settings
                else None
            )
            return
        if scale and solver == "clarabel":
            solver_options = {**CLARABEL_SCALED, **(solver_options or {})}
        self._solver, self._options = make_solver(solver, solver_options)
        # The program's variables are z = x / d, the scaled QP's (`equilibrate`; d = 1 unscaled).
        self.prog = MathematicalProgram()
        self.x = self.prog.NewContinuousVariables(num_vars, name)
        self._cost = self.prog.AddQuadraticCost(
            np.eye(num_vars), np.zeros(num_vars), self.x, is_convex=True
        ).evaluator()
        self._ineq = self._eq = None
        if num_ineq > 0:
            self._ineq = self.prog.AddLinearConstraint(
                np.zeros((num_ineq, num_vars)),
                np.full(num_ineq, -np.inf),
                np.full(num_ineq, np.inf),
                self.x,
            ).evaluator()
        if num_eq > 0:
            self._eq = self.prog.AddLinearEqualityConstraint(
                np.zeros((num_eq, num_vars)), np.zeros(num_eq), self.x
            ).evaluator()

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
            if self.num_ineq > 0:
                self._check("A", A, (self.num_ineq, n))
                self._check("lb", lb, (self.num_ineq,))
                self._check("ub", ub, (self.num_ineq,))
            if self.num_eq > 0:
                self._check("A_eq", A_eq, (self.num_eq, n))
                self._check("b_eq", b_eq, (self.num_eq,))
            self._shapes_checked = True
        m = self.num_ineq
        self._H, self._f = H, f
        if self._direct:
            self._cost.UpdateCoefficients(H, f, 0.0, True)  # (is_convex: no eigenvalue check)
            if m:
                self._ineq.UpdateCoefficients(A, lb, ub)
            return
        if not self.num_eq:  # the caller's arrays as they are (kept for a fallback)
            if m:
                self._A, self._lb, self._ub = A, lb, ub
        else:
            if m:
                self._A[:m], self._lb[:m], self._ub[:m] = A, lb, ub
            self._A[m:], self._lb[m:], self._ub[m:] = A_eq, b_eq, b_eq
        if self._equilibrate is not None:
            self._scaled = self._equilibrate(H, f, self._A, self._lb, self._ub)
        else:
            self._scaled = (H, f, self._A, self._lb, self._ub, np.ones(n))
        if self.solver_name == "daqp":
            return
        H_z, f_z, A_z, lb_z, ub_z, _ = self._scaled
        self._cost.UpdateCoefficients(H_z, f_z, 0.0, is_convex=True)
        if self._ineq is not None:
            self._ineq.UpdateCoefficients(A_z[:m], lb_z[:m], ub_z[:m])
        if self._eq is not None:
            self._eq.UpdateCoefficients(A_z[m:], lb_z[m:])

    def solve(self, initial_guess: np.ndarray | None = None) -> QpResult:
        """Solves with the current coefficients.

        Args:
            initial_guess: the warm start; a system passes the one it keeps in its Context.
                Without it, the last good solution of this program is used. DAQP takes its
                initial active set from it (the rows active there: the last tick's).
        """
        guess = self._guess if initial_guess is None else initial_guess
        if self.solver_name == "daqp":
            return self._solve_daqp(guess)
        # The program's variables are z = x / d (`equilibrate`), x unscaled.
        d = None if self._equilibrate is None else self._scaled[5]
        if self.solver_name == "clarabel":
            guess = None  # Drake's Clarabel ignores an initial guess: not even converted
        elif d is not None:
            guess = guess / d
        start = time.perf_counter()
        result = self._solver.Solve(self.prog, guess, self._options)
        wall = time.perf_counter() - start
        x = result.get_x_val()  # a new array: the program's only variables, in order
        if d is not None:
            x *= d
        found = result.is_success()
        ok = found and all_finite(x)
        details = result.get_solver_details()
        # Plain values, never the details object: its wrapper outlives the result (pydrake
        # keeps the result's AbstractValue, not the result) and stays in pybind's registry, and
        # a later Value allocated at the freed address came back as it (drake 1.58, CI).
        status_name, iterations_name = _DETAILS[self.solver_name]
        self.solver_status = getattr(details, status_name)
        if ok:
            self._guess = x
        return QpResult(
            x,
            ok,
            _FOUND if found else _status_name(result.get_solution_result()),
            details.solve_time,
            wall,
            getattr(details, iterations_name),
        )

    def _solve_daqp(self, guess: np.ndarray) -> QpResult:
        start = time.perf_counter()
        H, f, A, lb, ub, d = self._scaled
        if self._daqp is not None:
            x = np.empty(self.num_vars)
            exitflag, iterations, solve_time = self._daqp.solve(
                H, f, A, lb, ub, self._sense, d, guess, x
            )
        else:
            primal_start = guess / d if all_finite(guess) else None
            z, _, exitflag, info = daqp.solve(
                H, f, A, ub, lb, self._sense, primal_start=primal_start, **self._daqp_settings
            )
            x = z * d
            iterations, solve_time = info["iterations"], info["solve_time"]
            exitflag = exitflag if all_finite(x) else min(exitflag, 0)
        if exitflag < 1:
            return self._solve_fallback(exitflag, start)
        self._guess = x
        return QpResult(
            x=x,
            ok=True,
            status=_DAQP_STATUS.get(exitflag, f"daqp exitflag {exitflag}"),
            solve_time=float(solve_time),
            wall_time=time.perf_counter() - start,
            iterations=int(iterations),
        )

    def _solve_fallback(self, exitflag: int, start: float) -> QpResult:
        """DAQP failed: the same QP through MathematicalProgram (counted), or the failure."""
        status = _DAQP_STATUS.get(exitflag, f"daqp exitflag {exitflag}")
        if self._fallback_name is None:
            return QpResult(
                x=np.full(self.num_vars, np.nan),
                ok=False,
                status=status,
                solve_time=math.nan,
                wall_time=time.perf_counter() - start,
                iterations=-1,
            )
        if self._fallback is None:  # (the fallback solver's own DEFAULT_SCALE)
            self._fallback = ParametricQp(
                self.num_vars, self.num_ineq, self.num_eq, self._fallback_name, self._name
            )
        m = self.num_ineq
        self._fallback.update(
            self._H,
            self._f,
            self._A[:m] if m else None,
            self._lb[:m] if m else None,
            self._ub[:m] if m else None,
            self._A[m:] if self.num_eq else None,
            self._lb[m:] if self.num_eq else None,
        )
        self.num_fallbacks += 1
        result = self._fallback.solve()
        if result.ok:
            self._guess = result.x
        result.fallback = True
        result.status = f"{status}; {self._fallback_name}: {result.status}"
        result.wall_time = time.perf_counter() - start
        return result


# DAQP's exit flags (its documentation's "exitflag").
_DAQP_STATUS = {
    2: "kSolutionFound (soft constraints)",
    1: "kSolutionFound",
    -1: "kInfeasibleConstraints",
    -2: "daqp cycling",
    -3: "kUnbounded",
    -4: "daqp iteration limit",
    -5: "daqp nonconvex",
    -6: "daqp overdetermined initial active set",
    0: "daqp: non-finite solution",  # ours: DAQP said solved, x has a NaN or inf
}
