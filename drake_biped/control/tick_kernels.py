"""The tick's bookkeeping, compiled (numba, `cache=True`, compiled.py's style): the standard
outputs written into an OutputBuilder's arrays, the finite check of the robot state and the
diagnostics' entries.

Why compiled: the bookkeeping is a few dozen numpy calls on arrays of 2 to 12 entries, each
call 0.3-2 us of dispatch on this host, not arithmetic; one compiled call per piece costs about
a microsecond. The arithmetic is the numpy code's, operation by operation, so the numbers are
the same bits: elementwise IEEE operations in the same order, and the outputs' rates J v by
the BLAS call np.matmul makes (numpy's bundled OpenBLAS, bound by symbol as compiled.py binds
dgesv: cblas_dgemv for two rows or more, cblas_ddot for one, as numpy's matmul picks them).
Where numpy ships no OpenBLAS to bind the rates are a plain loop: the same to rounding.
"""

from __future__ import annotations

import glob
from pathlib import Path

import llvmlite.binding
import numba
import numpy as np

from drake_biped.control.compiled import _NJIT, array, kernel

_F8, _B, _I8 = numba.float64, numba.boolean, numba.int64
_C1, _A1, _C2 = array(1), array(1, "A"), array(2)


def _numpy_blas():
    """(cblas_dgemv, cblas_ddot) of numpy's bundled OpenBLAS (ILP64, `scipy_` prefix), or
    None."""
    root = Path(np.__file__).parent
    ptr, i64, f64 = numba.types.voidptr, numba.types.int64, numba.types.float64
    for pattern in ("../numpy.libs/libscipy_openblas64_*", ".dylibs/libscipy_openblas64_*"):
        for path in sorted(glob.glob(str(root / pattern))):
            llvmlite.binding.load_library_permanently(path)
            gemv = numba.types.ExternalFunction(
                "scipy_cblas_dgemv64_",
                numba.types.void(i64, i64, i64, i64, f64, ptr, i64, ptr, i64, f64, ptr, i64),
            )
            ddot = numba.types.ExternalFunction("scipy_cblas_ddot64_", f64(i64, ptr, i64, ptr, i64))
            return gemv, ddot
    return None


_BLAS = _numpy_blas()
HAVE_BLAS = _BLAS is not None
_COL_MAJOR, _TRANS = 102, 112  # CBLAS's enums

if HAVE_BLAS:
    _GEMV, _DDOT = _BLAS

    @_NJIT
    def matvec(J, v, out):
        """out = J v for C-ordered J (k, n) and contiguous v, out: np.matmul's BLAS call
        (the row-major J as a column-major J' times v; a single row: the dot product)."""
        k, n = J.shape
        if J.strides[1] != 8 or J.strides[0] != 8 * n or v.strides[0] != 8 or out.strides[0] != 8:
            for i in range(k):  # not the layout np.matmul hands BLAS as is: a plain loop
                s = 0.0
                for j in range(n):
                    s += J[i, j] * v[j]
                out[i] = s
        elif k == 1:
            out[0] = _DDOT(n, J.ctypes, 1, v.ctypes, 1)
        elif k > 1:
            _GEMV(_COL_MAJOR, _TRANS, n, k, 1.0, J.ctypes, n, v.ctypes, 1, 0.0, out.ctypes, 1)

else:  # a numpy without its OpenBLAS in numpy.libs

    @_NJIT
    def matvec(J, v, out):
        for i in range(J.shape[0]):
            s = 0.0
            for j in range(J.shape[1]):
                s += J[i, j] * v[j]
            out[i] = s


@kernel((_C1,))
def all_finite(x):
    """Whether every entry of the vector x is finite."""
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True


def output_workspace(max_outputs: int, torso_J: np.ndarray):
    """One flat array holding an OutputBuilder's arrays, built once: (work, y, y_d, eta, rate,
    J, bias, torso_J), the rest views of `work` (`com_torso_sole`'s layout; eta holds 2
    max_outputs entries, J is C-ordered (max_outputs, nv), torso_J a copy of the given row).
    Why: one argument for seven (numba's dispatch costs ~0.2 us an argument)."""
    m, nv = max_outputs, torso_J.shape[0]
    work = np.empty(6 * m + nv + m * nv)
    y, y_d, eta, rate, bias = (
        work[a * m : b * m] for a, b in ((0, 1), (1, 2), (2, 4), (4, 5), (5, 6))
    )
    row = work[6 * m : 6 * m + nv]
    row[:] = torso_J
    J = work[6 * m + nv :].reshape(m, nv)
    return work, y, y_d, eta, rate, J, bias, row


# The snapshot's COM and its Jacobian: from Drake's calls (RobotModel's default) a view (x and
# z of Drake's 3-vector) and rows of the F-ordered mass matrix, C-ordered from the compiled
# dynamics (RobotModel(compiled=True)).
_STANDARD = (_C1, _F8, _C1, _B) + (_F8,) * 9 + (_B, _C1, _C2, _C1, _C1, _C1, _C1, _C1)


@kernel(*((com, J_com, *_STANDARD) for com in (_A1, _C1) for J_com in (array(2, "F"), _C2)))
def com_torso_sole(
    com, J_com, com_Jdot_v, pitch, v,
    with_com_x, x_d, x_rate, x_accel, z_d, z_rate, z_accel, pitch_d, pitch_rate, pitch_accel,
    with_sole, pose, sole_J, sole_Jdot_v, p, p_rate, p_accel, work,
):  # fmt: skip
    """OutputBuilder.com (or com_z alone, without `with_com_x`), torso_pitch, sole (if
    `with_sole`) and build into the builder's arrays, `work` (`output_workspace`'s layout;
    outputs.py says what each row is); the operations are theirs, in their order. Returns the
    number of outputs k (the stack's rows; eta holds 2 k entries)."""
    nv = v.shape[0]
    m = (work.shape[0] - nv) // (6 + nv)
    y, y_d, eta, rate, bias = (
        work[:m],
        work[m : 2 * m],
        work[2 * m : 4 * m],
        work[4 * m : 5 * m],
        work[5 * m : 6 * m],
    )
    torso_J = work[6 * m : 6 * m + nv]
    J = work[6 * m + nv :].reshape((m, nv))
    i = 0
    if with_com_x:
        y[i], y_d[i], eta[i] = com[0], x_d, com[0] - x_d
        rate[i], bias[i] = x_rate, com_Jdot_v[0] - x_accel
        J[i, :nv] = J_com[0]
        i += 1
    y[i], y_d[i], eta[i] = com[1], z_d, com[1] - z_d
    rate[i], bias[i] = z_rate, com_Jdot_v[1] - z_accel
    J[i, :nv] = J_com[1]
    i += 1
    # torso_pitch: a planar coordinate, Jdot_v = 0
    y[i], y_d[i], eta[i] = pitch, pitch_d, pitch - pitch_d
    rate[i], bias[i] = pitch_rate, 0.0 - pitch_accel
    J[i, :nv] = torso_J
    i += 1
    if with_sole:  # x, z, pitch; the pitch turns about -y: its rate is -wy
        for r in range(3):
            sign = -1.0 if r == 2 else 1.0
            y[i], y_d[i], eta[i] = pose[r], p[r], pose[r] - p[r]
            rate[i] = p_rate[r]
            for j in range(nv):
                J[i, j] = sole_J[r, j] * sign
            bias[i] = sole_Jdot_v[r] * sign
            bias[i] -= p_accel[r]
            i += 1
    # build: e2_dot = J_e v - the targets' rates (every row of relative degree two)
    k = i
    e2_dot = eta[k : 2 * k]
    matvec(J[:k], v, e2_dot)
    for i in range(k):
        e2_dot[i] -= rate[i]
    return k


@kernel((_C1, _C1, _F8))
def any_at_limit(u, limits, margin):
    """Whether some |u_i| >= limits_i - margin (controller_io.relaxed_at_limit's test)."""
    for i in range(u.shape[0]):
        if abs(u[i]) - (limits[i] - margin) >= 0.0:
            return True
    return False


@kernel((_C1, _B, _F8, _F8, _F8, _I8, _I8, _B, _F8, _B))
def write_diagnostics(diag, ok, solve_time, V, delta, mode, iterations, late, tick_time, at_limit):
    """controller_io.write_diagnostics's entries into diag (DIAGNOSTICS' order)."""
    if not ok:
        diag[5] += 1
    diag[0] = 1.0 if ok else 0.0
    diag[1] = solve_time
    diag[2] = tick_time
    diag[3] = V
    diag[4] = delta if ok else 0.0
    diag[6] = mode
    diag[7] = iterations
    diag[8] = 1.0 if late else 0.0
    diag[9] = 1.0 if ok and at_limit else 0.0


@kernel((_C1, _C1, _C1, _I8, _I8))
def fill_tracking(values, y, y_d, start, num_tracked):
    """output_tracking = [actual, desired, active] of `num_tracked` outputs, the stack's k
    outputs y, y_d at entries start..start + k of each block, the rest 0."""
    values[:] = 0.0
    k = y.shape[0]
    for i in range(k):
        values[start + i] = y[i]
        values[num_tracked + start + i] = y_d[i]
        values[2 * num_tracked + start + i] = 1.0
