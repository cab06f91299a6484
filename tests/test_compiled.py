"""The compiled numeric core (drake_biped/control/compiled.py) computes what the numpy calls it
replaced computed: DAQP's C call gives daqp.solve's solutions on the recorded QPs, the KKT solve
np.linalg.solve's (least squares when singular). (The QP data of whole ticks against the
numpy code's: tests/test_tick_reference.py; the scaling: tests/test_qp_backends.py.)"""

import os
import subprocess
import sys
from pathlib import Path

import daqp
import numpy as np
import pytest

from drake_biped.bench.qp_backends import load_qps
from drake_biped.control import compiled
from drake_biped.control.clf_qp import _KktWorkspace
from drake_biped.control.qp import ParametricQp

REPO = Path(__file__).resolve().parents[1]
SNAPSHOTS = load_qps(Path(__file__).parent / "data" / "qp_snapshots.npz")


@pytest.mark.skipif(not compiled.HAVE_DAQP, reason="another daqp than 0.11: daqp.solve only")
def test_the_compiled_daqp_call_gives_daqp_solve_s_solutions_cold_and_warm():
    programs: dict = {}
    warm = 0
    for i, qp in enumerate(SNAPSHOTS):
        p = programs.setdefault(qp.key(), ParametricQp(*qp.key(), solver="daqp", fallback=None))
        assert p._daqp is not None
        guess = p._guess.copy()  # the last solution of this shape: the warm start
        p.update(*qp.update_args())
        H, f, A, lb, ub, d = p._scaled
        start = guess / d
        warm += bool(np.any(guess))
        z, _, exitflag, _ = daqp.solve(H, f, A, ub, lb, p._sense.copy(), primal_start=start)
        result = p.solve()
        assert result.ok and exitflag == 1, (i, result.status, exitflag)
        np.testing.assert_allclose(result.x, z * d, rtol=1e-9, atol=1e-9, err_msg=str(i))
    assert warm > len(SNAPSHOTS) // 2


def _kkt_case(rng, nv=7, nu=4, nc=6, rank=None):
    M = rng.standard_normal((nv, nv))
    M = M @ M.T + nv * np.eye(nv)
    J = rng.standard_normal((nc, nv))
    if rank is not None:  # dependent contact rows: the system is singular
        J[rank:] = J[:1]
    return M, rng.standard_normal(nv), J, rng.standard_normal(nc), rng.standard_normal(nv)


def _numpy_kkt(M, bias, J, Jdv, v, B, kd):
    nv, nu, nc = M.shape[0], B.shape[1], J.shape[0]
    kkt = np.block([[M, -J.T], [J, np.zeros((nc, nc))]])
    rhs = np.zeros((nv + nc, nu + 1))
    rhs[:nv, :nu], rhs[:nv, nu] = B, -bias
    rhs[nv:, nu] = -(Jdv + kd * (J @ v))
    return kkt, rhs


class _Snap:
    def __init__(self, M, bias, J, Jdv, v):
        self.M, self.bias, self.v, self._rows = M, bias, v, (J, Jdv)

    def contact_rows(self, stance):
        return self._rows


def test_the_kkt_solve_is_np_linalg_solve_and_least_squares_when_singular():
    rng = np.random.default_rng(3)
    B = np.vstack([np.zeros((3, 4)), np.eye(4)])
    for rank in (None, 2):
        M, bias, J, Jdv, v = _kkt_case(rng, rank=rank)
        kkt, rhs = _numpy_kkt(M, bias, J, Jdv, v, B, 20.0)
        got = _KktWorkspace(B, 6).solve(_Snap(M, bias, J, Jdv, v), ("left", "right"), 20.0)
        if rank is None:
            want = np.linalg.solve(kkt, rhs)
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
        else:
            want = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
            assert np.all(np.isfinite(got))


def test_the_lu_fallback_solves_as_np_linalg_solve():
    rng = np.random.default_rng(4)
    B = np.vstack([np.zeros((3, 4)), np.eye(4)])
    kkt, rhs = _numpy_kkt(*_kkt_case(rng), B, 20.0)
    a, b = kkt.copy(), rhs.copy()
    assert compiled.lu_solve(a, b)
    np.testing.assert_allclose(b, np.linalg.solve(kkt, rhs), rtol=1e-11, atol=1e-11)
    assert not compiled.lu_solve(np.zeros((3, 3)), np.ones((3, 1)))


def test_a_kkt_solution_that_overflows_goes_to_least_squares():
    """A pivot that is tiny but not zero: dgesv reports success and the solution is inf."""
    order = compiled.KKT_ORDER
    a, b = np.full((1, 1), 1e-300, order=order), np.full((1, 1), 1e300, order=order)
    assert not compiled._solve(a, b, np.array([1, 1, 0]), np.zeros(1, dtype=np.int64))


def _python(code: str, **env) -> subprocess.CompletedProcess:
    """`code` in a fresh interpreter (this checkout's package, the kernels' cache in a temporary
    folder unless env says otherwise)."""
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO), **env},
        capture_output=True,
        text=True,
        timeout=600,
    )


_KKT_CHECK = """
import numpy as np
from drake_biped.control import compiled
print(compiled.HAVE_LAPACK, compiled.KKT_ORDER)
rng, order, (nv, nu, nc) = np.random.default_rng(5), compiled.KKT_ORDER, (7, 4, 6)
M = rng.standard_normal((nv, nv))
M, J = M @ M.T + nv * np.eye(nv), rng.standard_normal((nc, nv))
bias, Jdv, v = rng.standard_normal(nv), rng.standard_normal(nc), rng.standard_normal(nv)
B = np.vstack([np.zeros((3, nu)), np.eye(nu)])
kkt, rhs, lu, sol = (np.zeros((nv + nc, k), order=order) for k in (nv + nc, nu + 1) * 2)
ints, ipiv = np.zeros(3, dtype=np.int64), np.zeros(nv + nc, dtype=np.int64)
assert compiled.contact_dynamics(M, bias, J, Jdv, v, 20.0, B, kkt, rhs, lu, sol, ints, ipiv)
want = np.linalg.solve(np.block([[M, -J.T], [J, np.zeros((nc, nc))]]), rhs)
np.testing.assert_allclose(sol, want, rtol=1e-11, atol=1e-11)
a, b = np.full((1, 1), 1e-300, order=order), np.full((1, 1), 1e300, order=order)
assert not compiled._solve(a, b, np.array([1, 1, 0]), np.zeros(1, dtype=np.int64))
print("ok")
"""


@pytest.mark.slow  # a fresh interpreter compiles the kernels (10-20 s on the shared machine)
def test_without_numpy_s_openblas_the_kkt_solve_is_the_compiled_lu(tmp_path):
    """A numpy that ships no OpenBLAS in numpy.libs (none found by the glob): the LU fallback,
    C-ordered arrays, the same solutions and the same refusal of an overflowing one."""
    hide = "import glob; glob.glob = lambda *args, **kwargs: []\n"
    out = _python(hide + _KKT_CHECK, NUMBA_CACHE_DIR=str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "C", "ok"]


@pytest.mark.slow  # a fresh interpreter compiles the kernels
def test_without_a_writable_cache_directory_the_kernels_compile_uncached(tmp_path):
    """numba finds no cache directory (a read-only install and home; here: its locators
    limited to the zip-file one, which does not apply): a warning, not an ImportError."""
    out = _python(
        _KKT_CHECK,
        NUMBA_CACHE_LOCATOR_CLASSES="numba.core.caching.ZipCacheLocator",
        NUMBA_CACHE_DIR=str(tmp_path),
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "F", "ok"]
    assert "compiling without a cache" in out.stderr
    assert not any(tmp_path.iterdir())


@pytest.mark.slow  # fresh interpreters compile the kernels (20-40 s on the shared machine)
def test_processes_compiling_at_once_into_an_empty_cache_leave_a_cache_the_next_one_loads(tmp_path):
    """A sweep's Ray workers on a fresh clone: two interpreters compile the same kernels into
    one empty cache directory at once; both solve right, and a third loads every kernel it
    calls from that cache (numba writes each cache file whole, by rename)."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "NUMBA_CACHE_DIR": str(tmp_path)}
    env["NUMBA_DEBUG_CACHE"] = "1"
    command = [sys.executable, "-c", _KKT_CHECK]
    both = [subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE, text=True)]
    both.append(subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE, text=True))
    outs = [p.communicate(timeout=600)[0] for p in both]
    assert [p.returncode for p in both] == [0, 0] and all("\nok\n" in o for o in outs)
    third = _python(_KKT_CHECK, NUMBA_CACHE_DIR=str(tmp_path), NUMBA_DEBUG_CACHE="1")
    assert third.returncode == 0 and "\nok\n" in third.stdout, third.stderr
    assert "data loaded" in third.stdout and "data saved" not in third.stdout, third.stdout
