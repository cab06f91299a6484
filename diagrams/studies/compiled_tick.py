"""Does a compiled numeric core pay for the CLF-QP tick (issue 12)? numba `@njit(cache=True)`
versions of the hot numeric path, A/B against the numpy code in one process, interleaved.

It measured the numpy code it patches, on the tree of commit 7a5c685~1 (`git worktree add
/tmp/before 7a5c685~1`, run there with PYTHONPATH=.); it paid, and
drake_biped/control/compiled.py now holds these kernels (the numpy side is gone from
control/*, so on later trees the study refuses to run: compare versions with
diagrams/studies/tick_pieces_ab.py). The kernels:

- the KKT solve of eq. (34) (`clf_qp._KktWorkspace`): the system filled and solved by
  LAPACK's dgesv from numpy's OpenBLAS, bound by symbol (numba's np.linalg needs scipy), or
  (`KKT_SOLVER = "lu"`) an LU with partial pivoting in numba (QP data 9e-13 from numpy's);
- DAQP's C function (daqp_quadprog, with daqp_primal_init_active for the warm start);
- the output CLF's row and tracking cost (`clf_qp.OutputClf.row`) and the wrench rows, written
  straight into the mode's QP arrays (`ClfQp.assemble`);
- DAQP's scaling (`qp._Equilibrator`), into the backend's arrays (`ParametricQp.update`).

    python diagrams/studies/compiled_tick.py [--check] [--tight 3000] [--rounds 3]
        [--closed 2.0] [--scenario diagrams/studies/zmp_walking_daqp.yaml]

--check: the compiled path's QP data against the recorded ticks (tests/data/qp_reference.npz,
the ZMP walk and the stand), largest relative difference. The tight loop: `--tight` ticks on
fixed inputs (bench.tick.fixed_input_context), the two versions alternating in blocks of 100
ticks. The closed loop: the first `--closed` s of the scenario, each version in turn, `--rounds`
rounds alternating which goes first; --interleave N: one closed-loop run, the path switched
every N ticks (both under the same load). --first-call: the JIT's first-call time, a fresh
interpreter with the cache (NUMBA_CACHE_DIR) empty, then warm.
"""

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

from drake_biped.control import clf_qp, qp

NJIT = numba.njit(cache=True, nogil=True)


def _lapack_dgesv():
    """LAPACK's dgesv from the OpenBLAS numpy ships (the call np.linalg.solve makes), by symbol:
    numba's cache keeps a symbol, not a ctypes pointer."""
    import glob

    import llvmlite.binding

    libs = Path(np.__file__).parent.parent / "numpy.libs"
    for path in glob.glob(str(libs / "libscipy_openblas64_*.so")):
        llvmlite.binding.load_library_permanently(path)
        p = numba.types.voidptr
        return numba.types.ExternalFunction("scipy_dgesv_64_", numba.types.void(*[p] * 8))
    return None


_DGESV = _lapack_dgesv()


@NJIT
def lapack_solve(a, b, ints, ipiv):
    """dgesv on Fortran-ordered a (n, n) and b (n, m): ints = [n, m, info]."""
    _DGESV(
        ints[0:].ctypes, ints[1:].ctypes, a.ctypes, ints[0:].ctypes, ipiv.ctypes, b.ctypes,
        ints[0:].ctypes, ints[2:].ctypes,
    )  # fmt: skip
    return ints[2] == 0


@NJIT
def lu_solve(a, b):
    """a^-1 b in place (b gets the solution, a its LU factors); False if a pivot is zero or
    not finite (the caller then takes the least-squares solution)."""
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
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            lik = a[i, k] * inv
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


@NJIT
def contact_dynamics(M, bias, J, Jdv, v, kd, B, kkt, sol, ints, ipiv):
    """[V_u V_0; F_u F_0] of eq. (34) into sol (nv + nc, nu + 1); kkt is scratch."""
    nv, nu = B.shape
    nc = J.shape[0]
    for i in range(nv):
        for j in range(nv):
            kkt[i, j] = M[i, j]
        for j in range(nc):
            kkt[i, nv + j] = -J[j, i]
        for j in range(nu):
            sol[i, j] = B[i, j]
        sol[i, nu] = -bias[i]
    for i in range(nc):
        s = 0.0
        for j in range(nv):
            kkt[nv + i, j] = J[i, j]
            s += J[i, j] * v[j]
        for j in range(nc):
            kkt[nv + i, nv + j] = 0.0
        for j in range(nu):
            sol[nv + i, j] = 0.0
        sol[nv + i, nu] = s * -kd - Jdv[i]
    if ints.shape[0] == 0:
        return lu_solve(kkt, sol)
    ints[0], ints[1] = nv + nc, nu + 1
    return lapack_solve(kkt, sol, ints, ipiv)


@NJIT
def output_clf_and_wrenches(
    Je, bias_e, eta, sol, P, PF, PG2, rate, c, p, p1, reg, col, r, Aw, lbw, ubw, w0, caps,
    H, f, A, lb, ub, AL, g,
):  # fmt: skip
    """The output CLF's row and cost (OutputClf.row) and the wrench rows (ClfQp.assemble)
    written into the mode's H, f, A, lb, ub; returns V. AL (k, nu + 1), g (nu + 1) scratch."""
    k, nv = Je.shape
    nu = sol.shape[1] - 1
    for i in range(k):  # [A L_f] = J_e [V_u V_0] + [0 bias_e]
        for j in range(nu + 1):
            s = 0.0
            for m in range(nv):
                s += Je[i, m] * sol[m, j]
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
    for j in range(nu + 1):  # g = LgV [A L_f], LgV = eta' PG2
        s = 0.0
        for i in range(k):
            lg = 0.0
            for m in range(ne):
                lg += eta[m] * PG2[m, i]
            s += lg * AL[i, j]
        g[j] = s
    for i in range(nu):  # the tracking cost 2 [A L_f]'[A L_f] over u, the regularization
        for j in range(i, nu + 1):
            s = 0.0
            for m in range(k):
                s += AL[m, i] * AL[m, j]
            s *= 2.0
            if j < nu:
                H[i, j] = reg[i, j] + s
                H[j, i] = reg[j, i] + s
            else:
                f[i] = s
        A[r, i] = c * g[i]
    H[col, col], f[col] = p, p1
    ub[r] = -c * (rate * V + LfV + g[nu])
    nw = Aw.shape[0]
    per = lbw.shape[0] // caps.shape[0]
    for i in range(nw):  # the wrench rows: Aw [F_u F_0]
        for j in range(nu + 1):
            s = 0.0
            for m in range(Aw.shape[1]):
                s += Aw[i, m] * sol[nv + m, j]
            if j < nu:
                A[w0 + i, j] = s
            else:
                lb[w0 + i] = lbw[i] - s
                ub[w0 + i] = ubw[i] - s
                if i % per == 0:  # row 0 of each sole: Fz <= cap
                    ub[w0 + i] = caps[i // per] - s
    return V


@NJIT
def equilibrate(H, f, A, lb, ub, Hs, fs, As, lbs, ubs, d):
    """qp._Equilibrator's scaling, into the kept arrays."""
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


def _daqp_functions():
    """DAQP's C functions, by symbol from the daqp package's extension (which links the
    library in); the structs' layouts are those of daqp 0.11's daqp.pxd."""
    import daqp
    import llvmlite.binding

    llvmlite.binding.load_library_permanently(daqp.__file__)
    p = numba.types.voidptr
    return (
        numba.types.ExternalFunction("daqp_quadprog", numba.types.int32(p, p, p)),
        numba.types.ExternalFunction("daqp_default_settings", numba.types.int32(p)),
        numba.types.ExternalFunction("daqp_primal_init_active", numba.types.void(p, p)),
    )


_QUADPROG, _DEFAULT_SETTINGS, _PRIMAL_INIT_ACTIVE = _daqp_functions()


@NJIT
def daqp_default_settings(settings):
    return _DEFAULT_SETTINGS(settings.ctypes)


@NJIT
def daqp_solve(H, f, A, ub, lb, sense0, d, guess, x, work, problem, result, settings):
    """daqp.solve(H, f, A, ub, lb, sense, primal_start=guess / d) on the scaled QP, x = z d;
    returns (exitflag, iterations, solve_time). work: (z, lam, start, sense) scratch."""
    z, lam, start, sense = work
    n, m = f.shape[0], lb.shape[0]
    warm = True
    for i in range(n):
        start[i] = guess[i] / d[i]
        if not np.isfinite(start[i]):
            warm = False
    for i in range(m):
        sense[i] = sense0[i]  # DAQP marks its active set in sense: a fresh copy each solve
    pi, pp = problem.view(np.int32), problem.view(np.uint64)
    # DAQPProblem: int n, m, ms; double *H, *f, *A, *bupper, *blower; int *sense,
    # *break_points; int nh, problem_type
    pi[0], pi[1], pi[2] = n, m, 0
    pp[2], pp[3], pp[4] = H.ctypes.data, f.ctypes.data, A.ctypes.data
    pp[5], pp[6], pp[7], pp[8] = ub.ctypes.data, lb.ctypes.data, sense.ctypes.data, 0
    pi[18], pi[19] = 0, 0
    if warm:
        _PRIMAL_INIT_ACTIVE(problem.ctypes, start.ctypes)
    # DAQPResult: double *x, *lam, fval, soft_slack; int exitflag, iter, nodes; double
    # solve_time, setup_time
    rp, ri, rd = result.view(np.uint64), result.view(np.int32), result.view(np.float64)
    rp[0], rp[1] = z.ctypes.data, lam.ctypes.data
    _QUADPROG(result.ctypes, problem.ctypes, settings.ctypes)
    for i in range(n):
        x[i] = z[i] * d[i]
    return ri[8], ri[9], rd[6]


class _DaqpCall:
    def __init__(self, n, m):
        self.work = (np.zeros(n), np.zeros(m), np.zeros(n), np.zeros(m, dtype=np.int32))
        self.problem, self.result = np.zeros(80, np.uint8), np.zeros(64, np.uint8)
        self.settings = np.zeros(512, np.uint8)  # more than sizeof(DAQPSettings)
        daqp_default_settings(self.settings)


# --- the compiled path behind the same API (patched in and out for the A/B) ---

KKT_SOLVER = "lapack"  # or "lu" (lu_solve)
_ORIGINAL = {
    "assemble": clf_qp.ClfQp.assemble,
    "update": qp.ParametricQp.update,
    "solve_daqp": qp.ParametricQp._solve_daqp,
}


@NJIT
def clf_qp_coefficients(
    M, bias, J, Jdv, v, Je, bias_e, eta, sol, caps, H, f, A, lb, ub, mode, floats, ints, arrays
):
    """contact_dynamics and output_clf_and_wrenches in one call: False if the KKT system is
    singular. mode = (B, P, PF, PG2, reg, Aw, lbw, ubw), floats = (kd, rate, c, p, p1),
    ints = (col, r, w0), arrays = (kkt, dgesv ints, ipiv, AL, g)."""
    B, P, PF, PG2, reg, Aw, lbw, ubw = mode
    kd, rate, c, p, p1 = floats
    col, r, w0 = ints
    kkt, dgesv_ints, ipiv, AL, g = arrays
    if not contact_dynamics(M, bias, J, Jdv, v, kd, B, kkt, sol, dgesv_ints, ipiv):
        return False, 0.0
    V = output_clf_and_wrenches(
        Je, bias_e, eta, sol, P, PF, PG2, rate, c, p, p1, reg, col, r, Aw, lbw, ubw, w0, caps,
        H, f, A, lb, ub, AL, g,
    )  # fmt: skip
    return True, V


def _mode_data(self, stance, outputs):
    nv, nu = self.nv, self.nu
    n = nv + 3 * len(stance)
    lapack = KKT_SOLVER == "lapack" and _DGESV is not None
    clf, out = self.output_clf._clfs[stance], self.output_clf
    p, p1 = out._relaxation[stance]
    Aw, lbw, ubw = self._stacked_wrench[len(stance)]
    clf_rows, w = self._row_indices[stance]
    return (
        "F" if lapack else "C",
        (self.B, clf.P, clf._PF, clf._PG2, self._torque_regularization, Aw, lbw, ubw),
        (self.config.contact_damping, clf.rate, clf.normalization, p, p1),
        (self._slack_cols[0], clf_rows[0], w.start),
        (
            np.empty((n, n), order="F" if lapack else "C"),
            np.zeros(3 if lapack else 0, dtype=np.int64),
            np.zeros(n, dtype=np.int64),
            np.empty((len(outputs.names), nu + 1)),
            np.empty(nu + 1),
        ),
        np.full(len(stance), np.inf),
        (clf.num_rd1, clf.num_outputs),
        {"delta": 1.0 / clf.normalization},
        (n, nu + 1),
    )


def _compiled_assemble(self, snap, problem):
    if not _STATE["on"] or len(self.terms) > 1:  # the study covers the output CLF alone
        return _ORIGINAL["assemble"](self, snap, problem)
    stance, outputs = problem.stance, problem.outputs
    modes = self.__dict__.setdefault("_study_modes", {})
    data = modes.get(stance)
    if data is None:
        if stance not in self._kkt or not stance:
            return _ORIGINAL["assemble"](self, snap, problem)
        data = modes[stance] = _mode_data(self, stance, outputs)
    order, mode, floats, ints, arrays, caps, kinds, scales, shape = data
    if (outputs.num_rd1, outputs.num_outputs) != kinds:
        return _ORIGINAL["assemble"](self, snap, problem)
    if problem.fz_max:
        fmin = self.config.min_normal_force
        for i, leg in enumerate(stance):
            caps[i] = max(problem.fz_max.get(leg, np.inf), fmin)
    else:
        caps[:] = np.inf
    J, Jdv = snap.contact_rows(stance)
    sol = np.empty(shape, order=order)
    H, f = self._cost[stance]
    A_in, lb, ub = self._templates[stance]
    ok, V = clf_qp_coefficients(
        snap.M, snap.bias, J, Jdv, snap.v, outputs.J, outputs.bias, outputs.eta, sol, caps,
        H, f, A_in, lb, ub, mode, floats, ints, arrays,
    )  # fmt: skip
    if not ok:
        return _ORIGINAL["assemble"](self, snap, problem)
    dyn = clf_qp.ContactDynamics.of(sol, self.nv)
    values = {"delta": V}
    blocks = self._blocks.get(stance)
    if blocks is None:
        blocks = self._blocks[stance] = clf_qp.ClfQpBlocks(
            H, f, A_in, lb, ub, dyn, stance, values, self.layout, scales, self._slack_col_of
        )
    else:
        blocks.dynamics, blocks.values, blocks.slack_scales = dyn, values, scales
    return blocks


def _compiled_update(self, H, f, A=None, lb=None, ub=None, A_eq=None, b_eq=None):
    if not _STATE["on"] or self.solver_name != "daqp" or self.num_eq or not self._shapes_checked:
        return _ORIGINAL["update"](self, H, f, A, lb, ub, A_eq, b_eq)
    self._H, self._f = H, f
    self._A, self._lb, self._ub = A, lb, ub
    e = self._equilibrate
    equilibrate(H, f, A, lb, ub, e.H, e.f, e.A, e.lb, e.ub, e.d)
    self._scaled = (e.H, e.f, e.A, e.lb, e.ub, e.d)


def _compiled_solve_daqp(self, guess):
    if not _STATE["on"] or self._daqp_settings:
        return _ORIGINAL["solve_daqp"](self, guess)
    start = time.perf_counter()
    call = self.__dict__.get("_study_daqp")
    if call is None:
        call = self._study_daqp = _DaqpCall(self.num_vars, self.num_ineq + self.num_eq)
    H, f, A, lb, ub, d = self._scaled
    x = np.empty(self.num_vars)
    exitflag, iterations, solve_time = daqp_solve(
        H, f, A, ub, lb, self._sense, d, guess, x, call.work, call.problem, call.result,
        call.settings,
    )  # fmt: skip
    if not (exitflag >= 1 and qp.all_finite(x)):
        return self._solve_fallback(exitflag, start)
    self._guess = x
    return qp.QpResult(
        x=x,
        ok=True,
        status=qp._DAQP_STATUS.get(exitflag, f"daqp exitflag {exitflag}"),
        solve_time=solve_time,
        wall_time=time.perf_counter() - start,
        iterations=iterations,
    )


_STATE = {"on": False}


def use_compiled(on: bool) -> None:
    """Switches the path; the methods stay patched (a TickProfiler wraps them once)."""
    if not _STATE.get("installed"):
        clf_qp.ClfQp.assemble = _compiled_assemble
        qp.ParametricQp.update = _compiled_update
        qp.ParametricQp._solve_daqp = _compiled_solve_daqp
        _STATE["installed"] = True
    _STATE["on"] = on


# --- the measurements ---

ROOT = Path(__file__).resolve().parents[2]


def check() -> None:
    """The compiled path's QP data against the recorded ticks (as tests/test_tick_reference)."""
    from drake_biped.bench import qp_reference
    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario

    reference = qp_reference.load(ROOT / "tests" / "data" / "qp_reference.npz")
    use_compiled(True)
    try:
        for stem in ("stand", "zmp_walking"):
            controller = build_diagram(load_scenario(DIAGRAMS / f"{stem}.yaml")).controller
            worst = 0.0
            for row in reference[stem]:
                data = qp_reference.replay(controller, row)
                for key in ("H", "f", "A", "lb", "ub"):
                    e, a = row[key], data[key]
                    finite = np.isfinite(e)
                    assert np.array_equal(np.isfinite(a), finite), (stem, key)
                    err = np.abs(a[finite] - e[finite]) / np.maximum(1.0, np.abs(e[finite]))
                    worst = max(worst, float(np.max(err, initial=0.0)))
            print(f"check {stem}: {len(reference[stem])} ticks, largest difference {worst:.1e}")
    finally:
        use_compiled(False)


def tight(scenario, ticks: int) -> None:
    from drake_biped.bench.tick import TickProfiler, fixed_input_context
    from drake_biped.diagram import build_diagram

    use_compiled(True)  # compile outside the timing
    rows = {False: [], True: []}
    with TickProfiler() as profiler:
        c, ctx = fixed_input_context(build_diagram(scenario), 0.5)
        c.EvalUniquePeriodicDiscreteUpdate(ctx)
        for block in range(ticks // 100):
            on = bool(block % 2)
            use_compiled(on)
            start = len(profiler.ticks)
            for _ in range(100):
                ctx.SetTime(0.5)
                c.EvalUniquePeriodicDiscreteUpdate(ctx)
            rows[on] += profiler.ticks[start + 5 :]
    use_compiled(False)
    _table("tight loop", rows)


def _table(label: str, rows: dict) -> None:
    from drake_biped.bench.tick import PIECES

    print(f"\n{label}: median [us] (p10), numpy / compiled, {len(rows[True])} ticks each")
    for piece in ("tick", *PIECES, "bookkeeping"):
        cells = []
        for on in (False, True):
            if piece == "bookkeeping":
                x = np.array([r["tick"] - sum(r[p] for p in PIECES) for r in rows[on]])
            else:
                x = np.array([r[piece] for r in rows[on]])
            cells.append(f"{1e6 * np.median(x):6.1f} ({1e6 * np.percentile(x, 10):5.1f})")
        print(f"  {piece:>11}: " + " / ".join(cells))
    a = np.median([r["tick"] for r in rows[False]])
    b = np.median([r["tick"] for r in rows[True]])
    print(f"  tick median change: {100 * (b - a) / a:+.1f} %")


def closed(scenario, duration: float, rounds: int) -> None:
    import dataclasses

    from drake_biped.bench.tick import TickProfiler
    from drake_biped.run import simulate

    scenario = dataclasses.replace(scenario, duration=duration)
    rows = {False: [], True: []}
    summary = {False: [], True: []}
    for k in range(rounds):
        for on in (False, True) if k % 2 == 0 else (True, False):
            use_compiled(on)
            with TickProfiler() as profiler:
                sim = simulate(scenario, progress=False)
            use_compiled(False)
            ticks = profiler.ticks[1:]
            rows[on] += ticks
            med = 1e6 * np.median([r["tick"] for r in ticks])
            fails = int(sim.log.diagnostic("num_failures")[-1])
            summary[on].append(med)
            print(
                f"round {k} {'compiled' if on else 'numpy   '}: tick median {med:.0f} us, "
                f"wall {sim.run['wall_time_s']:.2f} s, fell {sim.run['fell']}, "
                f"QP failures {fails}, "
                f"load {os.getloadavg()[0]:.1f}",
                flush=True,
            )
    _table(f"closed loop ({duration} s, {rounds} rounds, all ticks pooled)", rows)
    a, b = np.median(summary[False]), np.median(summary[True])
    change = 100 * (b - a) / a
    print(f"  per-run medians, median over rounds: {a:.0f} / {b:.0f} us ({change:+.1f} %)")


def interleaved(scenario, duration: float, block: int) -> None:
    """One closed-loop run, the path switched every `block` ticks (both versions under the
    same load, the same walk: their QP data agree to 1e-13)."""
    import dataclasses

    from drake_biped.bench.tick import TickProfiler
    from drake_biped.run import simulate
    from drake_biped.systems.qp_controller import QpController

    use_compiled(True)
    tick = QpController._tick
    count = [0]
    used = []

    def switching(controller, context, discrete_state):
        count[0] += 1
        _STATE["on"] = (count[0] // block) % 2 == 1
        used.append(_STATE["on"])
        return tick(controller, context, discrete_state)

    QpController._tick = switching
    try:
        with TickProfiler() as profiler:
            sim = simulate(dataclasses.replace(scenario, duration=duration), progress=False)
    finally:
        QpController._tick = tick
        use_compiled(False)
    rows = {False: [], True: []}
    for on, row in zip(used[1:], profiler.ticks[1:], strict=True):
        rows[on].append(row)
    fails = int(sim.log.diagnostic("num_failures")[-1])
    print(f"\ninterleaved run: fell {sim.run['fell']}, QP failures {fails}")
    _table(f"closed loop ({duration} s, switched every {block} ticks)", rows)


_FIRST_CALL = """
import time
t0 = time.perf_counter()
import diagrams.studies.compiled_tick as s
t1 = time.perf_counter()
import numpy as np
a = np.eye(13) + 0.1; b = np.ones((13, 8)); s.lu_solve(a, b)
M = np.eye(7); J = np.ones((6, 7)); sol = np.empty((13, 5)); kkt = np.empty((13, 13))
s.contact_dynamics(M, np.zeros(7), J, np.zeros(6), np.zeros(7), 20.0, np.ones((7, 4)), kkt, sol,
    np.zeros(0, np.int64), np.zeros(13, np.int64))
kkt, sol = np.asfortranarray(kkt), np.asfortranarray(sol)
s.contact_dynamics(M, np.zeros(7), J, np.zeros(6), np.zeros(7), 20.0, np.ones((7, 4)), kkt, sol,
    np.zeros(3, np.int64), np.zeros(13, np.int64))
s.output_clf_and_wrenches(np.ones((3, 7)), np.zeros(3), np.zeros(6), sol, np.eye(6), np.eye(6),
    np.ones((6, 3)), 1.0, 1.0, 1.0, 1.0, np.eye(4), 4, 0, np.ones((12, 6)), np.zeros(12),
    np.zeros(12), 8, np.zeros(2), np.eye(5), np.zeros(5), np.zeros((20, 5)), np.zeros(20),
    np.zeros(20), np.empty((3, 5)), np.empty(5))
H = np.eye(5); A = np.ones((20, 5))
s.equilibrate(H, np.zeros(5), A, np.zeros(20), np.zeros(20), np.eye(5), np.zeros(5),
    np.ones((20, 5)), np.zeros(20), np.zeros(20), np.ones(5))
t2 = time.perf_counter()
print(f"import {t1 - t0:.2f} s, first calls {t2 - t1:.2f} s")
"""


def first_call() -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
        for label in ("empty cache", "cached"):
            out = subprocess.run(
                [sys.executable, "-c", _FIRST_CALL], env=env, cwd=ROOT, capture_output=True,
                text=True, check=True,
            ).stdout.strip()  # fmt: skip
            print(f"JIT, fresh interpreter, {label}: {out}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--tight", type=int, default=3000)
    parser.add_argument("--closed", type=float, default=2.0)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--first-call", action="store_true")
    parser.add_argument("--interleave", type=int, default=0, help="switch every N ticks")
    parser.add_argument(
        "--scenario", type=Path, default=ROOT / "diagrams" / "studies" / "zmp_walking_daqp.yaml"
    )
    args = parser.parse_args(argv)
    import importlib.util

    if importlib.util.find_spec("drake_biped.control.compiled") is not None:
        print("this tree ships the compiled core: run the study on 7a5c685~1 (docstring)")
        return 2
    from drake_biped.scenario import load_scenario

    print(f"numba {numba.__version__}, numpy {np.__version__}, load {os.getloadavg()}")
    if args.first_call:
        first_call()
    if args.check:
        check()
    scenario = load_scenario(args.scenario)
    start = time.perf_counter()
    if args.tight:
        tight(scenario, args.tight)
    if args.closed > 0 and args.interleave > 0:
        interleaved(scenario, args.closed, args.interleave)
    if args.closed > 0 and args.rounds > 0:
        closed(scenario, args.closed, args.rounds)
    print(f"\n{time.perf_counter() - start:.0f} s, load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
