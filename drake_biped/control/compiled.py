"""The CLF-QP tick's numeric core, compiled (numba, `cache=True`): the KKT solve of eq. (34),
the output CLF's row and tracking cost, the wrench rows, DAQP's scaling and DAQP's C call.

Why compiled: the tick's numbers are small (a 13 x 13 KKT system, 7 x 18 QP rows), so numpy
spent it in 150-200 calls of 0.3-2 us each, not in arithmetic; one compiled call per piece takes
25-30 % off the ZMP walk's closed-loop tick (README "Timing", "A compiled numeric core";
diagrams/studies/compiled_tick.py of commit 7a5c685~1 measured it). The math is each caller's
(clf_qp.py, qp.py say what each kernel computes); the kernels keep numpy's order of operations
where it matters, and the KKT solve is LAPACK's dgesv from the OpenBLAS numpy ships, the very
call np.linalg.solve makes, so the QP data match the numpy code's to 1e-13
(tests/test_tick_reference.py).

External C functions are bound by symbol (numba's cache keeps a symbol, not a ctypes pointer):
the libraries are loaded into the process before any kernel is compiled or loaded from its
cache. The cache sits in drake_biped/control/__pycache__ (numba's in-tree cache; numba falls
back to a per-user cache directory where the package's folder is read-only), or in
$NUMBA_CACHE_DIR. A fresh clone compiles once, a few seconds; later processes load it (processes
compiling at once, as a sweep's Ray workers on a fresh clone, each compile; numba writes its
cache files whole, by rename). With no writable cache directory at all the kernels compile in
each process, with a warning, instead of failing at import.

Warm-up (`kernel`, `register`, `warm_up`): numba compiles a kernel (or loads it from its cache)
on its first call, which would land in a simulation's first tick (8 s on an empty cache, 0.3 s
loading a filled one, on the 2-core host: a stall in the live app, a tick outlier). Each kernel
is registered with the argument types of its call sites; `warm_up()` compiles or loads every
registered kernel for those types, and the controller calls it when it is built
(systems/qp_controller.py), not at import: a process that imports the package but never ticks
(the CLI's checks, plotting a record, a test of the scenario parser) pays nothing.
tests/test_warm_up.py checks that a built controller's first tick makes numba compile or load
nothing.
"""

from __future__ import annotations

import functools
import glob
import importlib.metadata
import sys
import time
import warnings
from pathlib import Path

import daqp
import llvmlite.binding
import numba
import numpy as np
from numba.core import event as numba_event
from numba.core.dispatcher import Dispatcher

_ptr = numba.types.voidptr


def _NJIT(func):
    """numba.njit, cached on disk where numba finds a writable cache directory."""
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except RuntimeError as error:  # numba: "cannot cache function ...: no locator available"
        if "no locator available" not in str(error):
            raise
        warnings.warn(
            f"{error}: compiling without a cache in every process (set NUMBA_CACHE_DIR)",
            stacklevel=2,
        )
        return numba.njit(nogil=True)(func)


# ---- warm-up: compile (or load) every kernel before the first tick ---------------------------
def array(ndim: int, layout: str = "C", dtype=numba.float64) -> numba.types.Array:
    """numba's type of a writable, aligned array: layout "C", "F" or "A" (a view: a slice of
    columns, a transposed block), for `register`'s example types."""
    return numba.types.Array(dtype, ndim, layout)


_F8 = numba.float64
_C1, _C2, _F2, _A2 = array(1), array(2), array(2, "F"), array(2, "A")
_I8, _I4 = array(1, dtype=numba.int64), array(1, dtype=numba.int32)
_U1 = array(1, dtype=numba.uint8)

# [dispatcher, argument-type tuples or callables giving them, which of them are compiled or loaded,
#  whether to lock it after]
_REGISTRY: list[list] = []


def register(dispatcher, *examples, lock: bool = False) -> None:
    """Records a numba dispatcher with the argument types of its call sites, for `warm_up`.

    Each example is a tuple of numba types (`array(2, "F")`, `numba.float64`) or of example
    values (their `numba.typeof`), or a callable returning such a tuple (evaluated at warm-up,
    e.g. where the types depend on a module-level switch). The types must be the call sites'
    exactly: a C-ordered array where a call passes an F-ordered one leaves a compile in the
    first tick (tests/test_warm_up.py finds it). With `lock`, warm_up then disables compiling
    for it: a call converts its arrays to the compiled types (e.g. "A" arrays take any layout)
    instead of compiling for them."""
    _REGISTRY.append([dispatcher, examples, set(), lock])


def kernel(*examples, lock: bool = False):
    """A kernel: numba.njit(cache=True, nogil=True) (`_NJIT`), registered with `examples`
    (`register`) so that `warm_up` compiles or loads it before the first tick.

        @compiled.kernel((compiled.array(2), numba.float64))
        def scale(a, s): ...
    """

    def wrap(func):
        dispatcher = _NJIT(func)
        register(dispatcher, *examples, lock=lock)
        return dispatcher

    return wrap


class _CompileReporter(numba_event.Listener):
    """Says, on stderr, which registered kernel numba compiles (not a cache load: numba raises
    "numba:compile" only on a cache miss), before the compile starts (the functions it calls,
    numba's own among them, compile inside it)."""

    def __init__(self):
        self.compiled: list[str] = []
        self._kernels = {id(entry[0]) for entry in _REGISTRY}

    def on_start(self, event):
        dispatcher = event.data["dispatcher"]
        if id(dispatcher) not in self._kernels:
            return
        name = dispatcher.py_func.__qualname__
        if name in self.compiled:  # another signature of it
            return
        if not self.compiled:
            print(
                "drake_biped: compiling the controller's numba kernels (an empty cache: once; "
                "later processes load them) ...",
                file=sys.stderr,
                flush=True,
            )
        self.compiled.append(name)
        print(f"  compiling {name}", file=sys.stderr, flush=True)

    def on_end(self, event):
        pass


def _types(example) -> tuple:
    example = example() if callable(example) else example
    return tuple(a if isinstance(a, numba.types.Type) else numba.typeof(a) for a in example)


def warm_up() -> list[str]:
    """Compiles, or loads from numba's cache, every registered kernel for its example types
    (once per process: later calls do only what was registered since). Prints a line per
    kernel numba compiles (an empty or stale cache), none for a cache load. Returns the
    names of the kernels compiled (not loaded) in this call."""
    reporter = _CompileReporter()
    start = time.perf_counter()
    with numba_event.install_listener("numba:compile", reporter):
        for dispatcher, examples, done, lock in _REGISTRY:
            if not isinstance(dispatcher, Dispatcher):  # NUMBA_DISABLE_JIT: plain Python
                continue
            for i, example in enumerate(examples):
                if i not in done:
                    dispatcher.compile(_types(example))
                    done.add(i)
            if lock:
                dispatcher.disable_compile()
    if reporter.compiled:
        seconds = time.perf_counter() - start
        print(
            f"drake_biped: compiled {len(reporter.compiled)} kernels in {seconds:.1f} s",
            file=sys.stderr,
            flush=True,
        )
    return reporter.compiled


def _load(path: str) -> None:
    llvmlite.binding.load_library_permanently(path)


def _numpy_dgesv():
    """LAPACK's dgesv from numpy's bundled OpenBLAS (ILP64, `scipy_` prefix), or None."""
    root = Path(np.__file__).parent
    for pattern in ("../numpy.libs/libscipy_openblas64_*", ".dylibs/libscipy_openblas64_*"):
        for path in sorted(glob.glob(str(root / pattern))):
            _load(path)
            return numba.types.ExternalFunction("scipy_dgesv_64_", numba.types.void(*[_ptr] * 8))
    return None


_DGESV = _numpy_dgesv()
HAVE_LAPACK = _DGESV is not None
# DAQP's structs (DAQPProblem, DAQPResult) as daqp 0.11's daqp.pxd declares them; another
# version's layout is not assumed: its QPs go through daqp.solve.
HAVE_DAQP = importlib.metadata.version("daqp").startswith("0.11.")
if HAVE_DAQP:
    _load(daqp.__file__)  # the extension links the C library in
    _QUADPROG = numba.types.ExternalFunction("daqp_quadprog", numba.types.int32(*[_ptr] * 3))
    _DEFAULT_SETTINGS = numba.types.ExternalFunction(
        "daqp_default_settings", numba.types.int32(_ptr)
    )
    _PRIMAL_INIT_ACTIVE = numba.types.ExternalFunction(
        "daqp_primal_init_active", numba.types.void(_ptr, _ptr)
    )


@_NJIT
def lu_solve(a, b):
    """a^-1 b in place by LU with partial pivoting (b gets the solution); False if a pivot is
    zero or not finite. Where numpy ships no OpenBLAS to bind: the same solution to rounding."""
    n, m = a.shape[0], b.shape[1]
    for k in range(n):
        p, best = k, abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                p, best = i, abs(a[i, k])
        if not (best > 0.0 and best < np.inf):
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            for j in range(m):
                b[k, j], b[p, j] = b[p, j], b[k, j]
        for i in range(k + 1, n):
            lik = a[i, k] / a[k, k]
            a[i, k] = lik
            for j in range(k + 1, n):
                a[i, j] -= lik * a[k, j]
            for j in range(m):
                b[i, j] -= lik * b[k, j]
    for k in range(n - 1, -1, -1):
        for j in range(m):
            s = b[k, j]
            for i in range(k + 1, n):
                s -= a[k, i] * b[i, j]
            b[k, j] = s / a[k, k]
    return True


@_NJIT
def _all_finite(b):
    for j in range(b.shape[1]):
        for i in range(b.shape[0]):
            if not np.isfinite(b[i, j]):
                return False
    return True


if HAVE_LAPACK:

    @_NJIT
    def _solve(a, b, ints, ipiv):
        """dgesv on Fortran-ordered a (n, n), b (n, m); ints = [n, m, info]. False if U is
        singular (info > 0) or the solution overflows."""
        n, m, info = ints[0:].ctypes, ints[1:].ctypes, ints[2:].ctypes
        _DGESV(n, m, a.ctypes, n, ipiv.ctypes, b.ctypes, n, info)
        return ints[2] == 0 and _all_finite(b)

else:  # a numpy without its OpenBLAS in numpy.libs (tests/test_compiled.py runs it)

    @_NJIT
    def _solve(a, b, ints, ipiv):
        return lu_solve(a, b) and _all_finite(b)


KKT_ORDER = "F" if HAVE_LAPACK else "C"  # the KKT arrays' memory order (LAPACK's)


# M and B are Drake's (column-major), the KKT arrays KKT_ORDER
_K2 = array(2, KKT_ORDER)


@kernel((_F2, _C1, _C2, _C1, _C1, _F8, _F2, _K2, _K2, _K2, _K2, _I8, _I8))
def contact_dynamics(M, bias, J, Jdv, v, kd, B, kkt, rhs, lu, sol, ints, ipiv):
    """Fills the KKT system of eq. (34) (clf_qp._KktWorkspace), kkt [V_u V_0; F_u F_0] = rhs,
    and solves it: sol (nv + nc, nu + 1) gets [V_u V_0; F_u F_0]; lu (kkt's LU factors
    after), ints (3,) and ipiv (nv + nc,) are scratch. False if the system is singular (the
    caller takes the least-squares solution of kkt and rhs)."""
    nv, nu = B.shape
    nc = J.shape[0]
    for i in range(nv):
        for j in range(nv):
            kkt[i, j] = M[i, j]
        for j in range(nc):
            kkt[i, nv + j] = -J[j, i]
        for j in range(nu):
            rhs[i, j] = B[i, j]
        rhs[i, nu] = -bias[i]
    for i in range(nc):
        s = 0.0
        for j in range(nv):
            kkt[nv + i, j] = J[i, j]
            s += J[i, j] * v[j]
        for j in range(nc):
            kkt[nv + i, nv + j] = 0.0
        for j in range(nu):
            rhs[nv + i, j] = 0.0
        rhs[nv + i, nu] = s * -kd - Jdv[i]  # -(Jdot_v + k_d J v)
    lu[:, :] = kkt
    sol[:, :] = rhs
    ints[0], ints[1] = nv + nc, nu + 1
    return _solve(lu, sol, ints, ipiv)


@kernel((_C2, _C1, _C1, _A2, _C2, _C2, _C2, _F8, _F8, _C2, _A2, _C1, _C1, _C2, _C1))
def output_clf(Je, bias_e, eta, V_dyn, P, PF, PG2, rate, c, reg, H_uu, f_u, a, AL, g):
    """The output CLF's row and tracking cost (clf_qp.OutputClf): with [A L_f] = J_e [V_u V_0]
    + [0 bias_e] and g = L_g V [A L_f], writes H_uu = reg + 2 A'A, f_u = 2 A'L_f and the row's
    a = c L_g V A; returns (V, the row's bound -c (rate V + L_f V + L_g V L_f)).
    AL (k, nu + 1) and g (nu + 1,) are scratch."""
    k, nv = Je.shape
    nu = V_dyn.shape[1] - 1
    for i in range(k):
        for j in range(nu + 1):
            s = 0.0
            for m in range(nv):
                s += Je[i, m] * V_dyn[m, j]
            AL[i, j] = s
        AL[i, nu] += bias_e[i]
    ne = eta.shape[0]
    V = LfV = 0.0
    for i in range(ne):
        s = t = 0.0
        for j in range(ne):
            s += P[i, j] * eta[j]
            t += PF[i, j] * eta[j]
        V += eta[i] * s
        LfV += eta[i] * t
    for j in range(nu + 1):
        s = 0.0
        for i in range(k):
            lg = 0.0  # L_g V = eta' (2 P G)
            for m in range(ne):
                lg += eta[m] * PG2[m, i]
            s += lg * AL[i, j]
        g[j] = s
    for i in range(nu):
        for j in range(i, nu + 1):
            s = 0.0
            for m in range(k):
                s += AL[m, i] * AL[m, j]
            s *= 2.0
            if j < nu:
                H_uu[i, j] = reg[i, j] + s
                H_uu[j, i] = reg[j, i] + s
            else:
                f_u[i] = s
        a[i] = c * g[i]
    return V, -c * (rate * V + LfV + g[nu])


@kernel((_C2, _C1, _C1, _A2, _C1, _A2, _C1, _C1))
def wrench_rows(Aw, lbw, ubw, F, caps, A, lb, ub):
    """The wrench rows (clf_qp.ClfQp.assemble): A = Aw F_u, lb/ub = lbw/ubw - Aw F_0 with F =
    [F_u F_0], each sole's first row (Fz <= cap) bounded by caps[sole] - its offset."""
    nw, nu = Aw.shape[0], F.shape[1] - 1
    if caps.shape[0] == 0 or nw % caps.shape[0] != 0:
        if nw == 0:  # no sole in contact (a flight phase): no wrench rows
            return
        raise ValueError("wrench_rows: the rows are not the same number per sole of caps")
    per = nw // caps.shape[0]
    for i in range(nw):
        for j in range(nu + 1):
            s = 0.0
            for m in range(Aw.shape[1]):
                s += Aw[i, m] * F[m, j]
            if j < nu:
                A[i, j] = s
            else:
                lb[i] = lbw[i] - s
                ub[i] = (caps[i // per] if i % per == 0 else ubw[i]) - s


@kernel(
    (_F2, _C1, _C2, _C1, _C1, _F8, _F2, _K2, _K2, _K2, _K2, _I8, _I8)
    + (_C2, _C1, _C1, _C2, _C2, _C2, _F8, _F8, _C2, _A2, _C1, _C1, _C2, _C1)
    + (_C2, _C1, _C1, _C1, _A2, _C1, _C1)
)
def clf_assemble(
    M, bias, J, Jdv, v, kd, B, kkt, rhs, lu, sol, ints, ipiv,
    Je, bias_e, eta, P, PF, PG2, rate, c, reg, H_uu, f_u, a, AL, g,
    Aw, lbw, ubw, caps, A, lb, ub,
):  # fmt: skip
    """`contact_dynamics`, then with its solution sol = [V_u V_0; F_u F_0] `output_clf` and
    `wrench_rows`: the CLF-QP's coefficients that change every tick, in one call (clf_qp.ClfQp
    with the output CLF alone), the same kernels' numbers. Returns (solved, V, the CLF row's
    bound); not solved (a singular KKT system), nothing but the KKT arrays is written."""
    if not contact_dynamics(M, bias, J, Jdv, v, kd, B, kkt, rhs, lu, sol, ints, ipiv):
        return False, 0.0, 0.0
    nv = M.shape[0]
    V, bound = output_clf(Je, bias_e, eta, sol[:nv], P, PF, PG2, rate, c, reg, H_uu, f_u, a, AL, g)
    wrench_rows(Aw, lbw, ubw, sol[nv:], caps, A, lb, ub)
    return True, V, bound


@kernel((_C2, _C1, _C2, _C1, _C1, _C2, _C1, _C2, _C1, _C1, _C1))
def equilibrate(H, f, A, lb, ub, Hs, fs, As, lbs, ubs, d):
    """qp.equilibrate into kept arrays: d = diag(H)^-1/2 (1 where diag(H) <= 0), Hs = D H D,
    fs = D f, each row of A D and its bounds divided by its norm (1 for a zero row)."""
    n, m = f.shape[0], lb.shape[0]
    for i in range(n):
        x = np.sqrt(H[i, i])
        d[i] = 1.0 / x if x > 0.0 else 1.0
    for i in range(n):
        for j in range(n):
            Hs[i, j] = H[i, j] * (d[i] * d[j])
        fs[i] = f[i] * d[i]
    for i in range(m):
        s = 0.0
        for j in range(n):
            x = A[i, j] * d[j]
            As[i, j] = x
            s += x * x
        s = np.sqrt(s)
        if s == 0.0:
            s = 1.0
        for j in range(n):
            As[i, j] /= s
        lbs[i] = lb[i] / s
        ubs[i] = ub[i] / s


if HAVE_DAQP:

    @kernel((_U1,))
    def _default_settings(settings):
        return _DEFAULT_SETTINGS(settings.ctypes)

    @kernel((_C2, _C1, _C2, _C1, _C1, _I4) + (_C1,) * 6 + (_I4, _U1, _U1))
    def _daqp_solve(H, f, A, ub, lb, sense0, d, guess, x, z, lam, start, sense, problem, result):
        n, m = f.shape[0], lb.shape[0]
        warm = True
        for i in range(n):
            start[i] = guess[i] / d[i]
            warm = warm and np.isfinite(start[i])
        for i in range(m):
            sense[i] = sense0[i]  # DAQP marks its active set in sense: a fresh copy each solve
        # DAQPProblem: int n, m, ms; double *H, *f, *A, *bupper, *blower; int *sense,
        # *break_points; int nh, problem_type
        pi, pp = problem.view(np.int32), problem.view(np.uint64)
        pi[0], pi[1], pi[2] = n, m, 0
        pp[2], pp[3], pp[4] = H.ctypes.data, f.ctypes.data, A.ctypes.data
        pp[5], pp[6], pp[7], pp[8] = ub.ctypes.data, lb.ctypes.data, sense.ctypes.data, 0
        pi[18], pi[19] = 0, 0
        if warm:  # the initial active set: the rows active at the start (daqp.solve's)
            _PRIMAL_INIT_ACTIVE(problem.ctypes, start.ctypes)
        # DAQPResult: double *x, *lam, fval, soft_slack; int exitflag, iter, nodes; double
        # solve_time, setup_time
        rp, ri, rd = result.view(np.uint64), result.view(np.int32), result.view(np.float64)
        rp[0], rp[1] = z.ctypes.data, lam.ctypes.data
        _QUADPROG(result.ctypes, problem.ctypes, result[64:].ctypes)
        finite = True
        for i in range(n):
            x[i] = z[i] * d[i]
            finite = finite and np.isfinite(x[i])
        return ri[8] if finite else min(ri[8], 0), ri[9], rd[6]


class DaqpCall:
    """DAQP on a scaled QP of n variables and m rows from compiled code, as
    daqp.solve(H, f, A, ub, lb, sense, primal_start=guess / d) with DAQP's default settings
    (qp.ParametricQp, whose scaling gives H, f, A, lb, ub and d), x = d z.

    `solve` returns (exitflag, iterations, solve_time [s]); the exit flag is at most 0 when
    x is not finite. Where the compiled call disagrees with daqp.solve on a reference QP
    (`daqp_layout_ok`: the installed DAQP's structs are not daqp 0.11's), it is daqp.solve."""

    def __init__(self, n: int, m: int, check: bool = True):
        self._z, self._lam = np.zeros(n), np.zeros(m)
        self._start, self._sense = np.zeros(n), np.zeros(m, dtype=np.int32)
        self._problem = np.zeros(80, dtype=np.uint8)  # sizeof(DAQPProblem)
        # DAQPResult (64 bytes), then room for DAQPSettings, filled by DAQP itself
        self._result = np.zeros(64 + 512, dtype=np.uint8)
        warm_up()  # DAQP's kernels compiled here, said so, not by their first call
        _default_settings(self._result[64:])
        self.compiled = daqp_layout_ok() if check else True

    def solve(self, H, f, A, lb, ub, sense, d, guess, x) -> tuple[int, int, float]:
        if not self.compiled:
            return self._daqp_solve_py(H, f, A, lb, ub, sense, d, guess, x)
        return _daqp_solve(
            H, f, A, ub, lb, sense, d, guess, x, self._z, self._lam, self._start, self._sense,
            self._problem, self._result,
        )  # fmt: skip

    def _daqp_solve_py(self, H, f, A, lb, ub, sense, d, guess, x) -> tuple[int, int, float]:
        start = guess / d
        start = start if np.isfinite(start).all() else None
        z, _, exitflag, info = daqp.solve(H, f, A, ub, lb, sense.copy(), primal_start=start)
        self._lam[:] = info["lam"]
        np.multiply(z, d, out=x)
        exitflag = exitflag if np.isfinite(x).all() else min(exitflag, 0)
        return int(exitflag), int(info["iterations"]), float(info["solve_time"])


def _reference_qp():
    """A small QP that exercises every field the compiled call writes: three variables, an
    inequality row active at the optimum, an inactive one, an equality row (sense 5), a warm
    start on the active row (DAQP's initial active set), a scaling d != 1."""
    H = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 2.0]])
    f = np.array([-4.0, -3.0, 1.0])
    A = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 1.0]])
    ub, lb = np.array([0.5, 2.0, 0.25]), np.array([-np.inf, -2.0, 0.25])
    sense = np.array([0, 0, 5], dtype=np.int32)
    d, guess = np.array([1.0, 2.0, 0.5]), np.array([0.25, 0.5, 0.0])
    return H, f, A, lb, ub, sense, d, guess


@functools.cache
def daqp_layout_ok() -> bool:
    """Whether DAQP's C call from compiled code (daqp 0.11's struct layout, beyond the version
    gate HAVE_DAQP) gives daqp.solve's exit flag, iterations, solution, multipliers and cost
    on `_reference_qp`; if not, a warning, and DaqpCall goes through daqp.solve. Checked at
    the first DaqpCall (a controller's construction), which warms the kernels up (`warm_up`)."""
    warm_up()
    H, f, A, lb, ub, sense, d, guess = _reference_qp()
    call, x = DaqpCall(len(f), len(lb), check=False), np.zeros(len(f))
    flag, iterations, _ = call.solve(H, f, A, lb, ub, sense, d, guess, x)
    fval = call._result.view(np.float64)[2]  # DAQPResult.fval
    z, ref_fval, ref_flag, info = daqp.solve(H, f, A, ub, lb, sense.copy(), primal_start=guess / d)
    agree = (
        flag == ref_flag == 1
        and iterations == info["iterations"]
        and np.allclose(x, z * d, rtol=0.0, atol=1e-12)
        and np.allclose(call._lam, info["lam"], rtol=0.0, atol=1e-12)
        and abs(fval - ref_fval) <= 1e-12
    )
    if not agree:
        warnings.warn(
            f"daqp {importlib.metadata.version('daqp')}: the compiled DAQP call disagrees with "
            f"daqp.solve on a reference QP (exit flag {flag} vs {ref_flag}, x {x} vs {z * d}): "
            "its struct layout is not daqp 0.11's; solving through daqp.solve",
            stacklevel=2,
        )
    return bool(agree)
