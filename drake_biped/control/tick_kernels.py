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
from drake_biped.control.contact_mode import (
    OUT_CONFIRMED,
    OUT_LATE,
    OUT_STANCE,
    OUT_SWING,
    OUT_TARGET,
    OUT_TOUCHDOWN,
    walk_contact,
)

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
    """Whether some |u_i| >= limits_i - margin (a torque at its limit: finish_tick's test)."""
    for i in range(u.shape[0]):
        if abs(u[i]) - (limits[i] - margin) >= 0.0:
            return True
    return False


@kernel((_C1, _B, _F8, _F8, _F8, _I8, _I8, _B, _F8, _B))
def write_diagnostics(diag, ok, solve_time, V, delta, mode, iterations, late, tick_time, at_limit):
    """This tick's entries into diag (controller_io.DIAGNOSTICS' order; diag holds the
    previous tick's, for the failure count): qp_ok, the solver's time and iterations, V, delta
    (0 on a failure), the mode, the late touchdown, the tick's time, relaxed_at_torque_limit
    (on a good solve only), and one more failure if not ok."""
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


# ---- the stand's and the ZMP walk's `plan` in one call ---------------------------------------
# The tasks' memory (tasks/stand.COM_MEMORY, then zmp_tracking.CONTACT_MEMORY): its slots.
MEM_COM_X, MEM_COM_Z, MEM_CONFIRMED, MEM_TOUCHDOWN = range(4)
_SNAPSHOT = (_F8, _C1, _C2, _C1, _C1, _C1, _C1)  # pitch, v, J_soles, Jdot_v_soles, poses, work


@_NJIT
def _capture_com(memory, com):
    """stand.capture_com: the COM at the first tick, kept in memory[MEM_COM_X, MEM_COM_Z]."""
    if np.isnan(memory[MEM_COM_X]):
        memory[MEM_COM_X], memory[MEM_COM_Z] = com[0], com[1]
    return memory[MEM_COM_X], memory[MEM_COM_Z]


@kernel(
    *((com, J_com, _C1, _F8, _C1, _C1, _C1) for com in (_A1, _C1) for J_com in (array(2, "F"), _C2))
)
def stand_plan(com, J_com, com_Jdot_v, pitch, v, memory, work):
    """StandTask.plan's numbers: capture_com, then OutputBuilder.com_torso_sole of the COM held
    where it started and the torso upright (no sole), into `work`."""
    x0, z0 = _capture_com(memory, com)
    com_torso_sole(
        com, J_com, com_Jdot_v, pitch, v, True, x0, 0.0, 0.0, z0, 0.0, 0.0, 0.0, 0.0, 0.0,
        False, com_Jdot_v, J_com, com_Jdot_v, com_Jdot_v, com_Jdot_v, com_Jdot_v, work,
    )  # fmt: skip


_WALK = (_F8, _C1, _B, _C1, _C1, _B, _C2, _C1, _C1)  # t ... out


@kernel(
    *((*_WALK, com, J_com, _C1, *_SNAPSHOT) for com in (_A1, _C1) for J_com in (array(2, "F"), _C2))
)
def walk_plan(
    t, wrench, measured, memory, com_ref, with_ref, phases, params, out,
    com, J_com, com_Jdot_v, pitch, v, J_soles, Jdot_v_soles, pose_left, pose_right, work,
):  # fmt: skip
    """ZmpTrackingTask.plan's numbers in one call: capture_com, the contact decision and swing
    target (contact_mode.walk_contact into `out`, its confirmed step and touchdown time kept in
    memory, ScheduledContact.remember's), then OutputBuilder.com_torso_sole of the COM at
    com_ref (x, xdot, xddot) if `with_ref` else held at its start, COM z held, the torso
    upright and the swing sole (if any) at its target, into `work`. Returns the plan's key:
    0 supported (both soles), else the stance's code (contact_mode.STANCES) + 2 if late."""
    x0, z0 = _capture_com(memory, com)
    walk_contact(
        t, wrench, measured, int(memory[MEM_CONFIRMED]), memory[MEM_TOUCHDOWN], phases, params,
        out,
    )  # fmt: skip
    memory[MEM_CONFIRMED], memory[MEM_TOUCHDOWN] = out[OUT_CONFIRMED], out[OUT_TOUCHDOWN]
    if with_ref:
        x_d, x_rate, x_accel = com_ref[0], com_ref[1], com_ref[2]
    else:
        x_d, x_rate, x_accel = x0, 0.0, 0.0
    swing = int(out[OUT_SWING])
    leg = max(swing, 0)  # without a swing foot: the left sole's arrays, not read
    pose = pose_left if leg == 0 else pose_right
    target = out[OUT_TARGET:]
    com_torso_sole(
        com, J_com, com_Jdot_v, pitch, v, True, x_d, x_rate, x_accel, z0, 0.0, 0.0, 0.0, 0.0,
        0.0, swing >= 0, pose, J_soles[3 * leg : 3 * leg + 3], Jdot_v_soles[3 * leg : 3 * leg + 3],
        target[0:3], target[3:6], target[6:9], work,
    )  # fmt: skip
    if swing < 0:
        return 0
    return int(out[OUT_STANCE]) + (2 if out[OUT_LATE] > 0.0 else 0)


# ---- the tick's end: the state's blocks in one call ------------------------------------------
# finish_tick's `blocks`: where each block of the controller's state starts, and its length.
U_START, WARM_START, TRACKING_START, DIAG_START, NUM_U, NUM_WARM, NUM_TRACKED, NUM_DIAG = range(8)


@kernel(
    (_C1, array(1, dtype=numba.int64), _C1, _C1, _I8, _C1, _C1, _C1, _B)
    + (_F8,) * 3
    + (_I8, _I8, _B, _F8, _F8)
)
def finish_tick(
    x, blocks, y, y_d, start, u, z, limits, ok, solve_time, V, delta, mode, iterations, late,
    relaxed, margin,
):  # fmt: skip
    """The tick's writes into the controller's state x (`blocks`: U_START ... NUM_TRACKED):
    on a good solve the torques u and the warm start z; output_tracking of the stack's
    outputs y, y_d at entries start.. of each block (fill_tracking; start < 0: left to the
    caller); the diagnostics (write_diagnostics, with relaxed_at_torque_limit: delta above
    `relaxed` with some |u_i| within `margin` of its limit, any_at_limit's test; tick_time
    left to the caller)."""
    if ok:
        x[blocks[U_START] : blocks[U_START] + blocks[NUM_U]] = u
        x[blocks[WARM_START] : blocks[WARM_START] + blocks[NUM_WARM]] = z
    if start >= 0:
        k = blocks[NUM_TRACKED]
        t0 = blocks[TRACKING_START]
        fill_tracking(x[t0 : t0 + 3 * k], y, y_d, start, k)
    at_limit = ok and delta > relaxed and any_at_limit(u, limits, margin)
    d = blocks[DIAG_START]
    write_diagnostics(
        x[d : d + blocks[NUM_DIAG]], ok, solve_time, V, delta, mode, iterations, late, 0.0, at_limit
    )
