"""The human-inspired tick's numbers, compiled (numba, control/compiled.py's cache): the five
outputs of eq. (50) with their CWF targets (eq. 49) in error coordinates, the ideal tables'
point (R of eq. 51's ideal state and the state itself), the centroidal momentum's rows
(eqs. 46, 53-54) and the CLF-K row (eq. 59); `plan_tick`, the task's plan of a tick (the
first three and the ports they feed) in one call.

Why compiled: these are a few dozen numbers (six outputs, nine velocities), which numpy spent
in dozens of calls of 0.3-2 us each per tick; one call per piece does them, one call for the
plan's pieces (diagrams/studies/tick_pieces_ab.py and human_tick_ab.py measure it, README
"Timing"). The math is each caller's
(tasks/human_walking.py, control/angular_momentum.py say what each kernel computes); the
kernels keep numpy's order of operations elementwise and sum dot products in index order, so
the QP data match the numpy code's to rounding (tests/test_tick_reference.py,
tests/test_human_compiled.py).

The kernels take float64 arrays of any memory layout (numba's "A" arrays): they are compiled,
or loaded from numba's cache, by `load` when a task is built, for those types only, and then
locked, so a call converts a C- or F-ordered array instead of compiling for it (the robot's
snapshot may come from Drake's calls or a compiled kernel, with other layouts): a tick never
compiles.
"""

from __future__ import annotations

import numba
import numpy as np

from drake_biped.control.compiled import _NJIT, array, kernel, warm_up

_F8 = numba.float64
_A1, _A2, _C1 = array(1, "A"), array(2, "A"), array(1)
_I1 = array(1, dtype=numba.int64)

# The kernels below each do one piece; `plan_tick` does the task's plan of a tick in one call.
# Their bodies are the private functions (compiled for whatever arrays the callers pass, the
# public kernels' "A" arrays or plan_tick's views), so each piece's arithmetic lives once.


@kernel((_A1, _A1, _A2, _A2, _A1, _F8, _F8, _F8, _A1, _A1, _A1, _A2, _A1), lock=True)
def phase_outputs(q, v, rows, coef, guard, p_hip_plus, v_hip, step_time, y, y_d, eta, J, bias):
    """The outputs of eq. (50) in error coordinates (outputs.py's OutputStack arrays, k = n + 1
    rows: the hip velocity, then the n outputs y2 = C2 q against y_d(tau)) at the phase tau =
    (c_p q - p_hip^+) / v_hip; returns (tau, tau_dot).

    rows (n + 2, nv): c_p, the phase's row J_tau = c_p / v_hip, then C2. coef (9, n): the
    CWF's t-free coefficients (cwf.CwfWithDerivatives.coefficients), y_d = e (c0 cos + s0 sin)
    + a5, y_d' and y_d'' likewise; past step_time the targets are (guard, 0, 0). Per output:
    e = y - y_d, J_e = C2 - y_d' J_tau, bias = -y_d'' tau_dot^2 and e_dot = J_e v
    (outputs.phase_error: y2 is linear in q and tau's Jdot_v is zero); the hip velocity's
    e = c_p v - v_hip with J = c_p and bias 0."""
    return _phase_outputs(
        q, v, rows, coef, guard, p_hip_plus, v_hip, step_time, y, y_d, eta, J, bias
    )


@_NJIT
def _phase_outputs(q, v, rows, coef, guard, p_hip_plus, v_hip, step_time, y, y_d, eta, J, bias):
    n, nv = rows.shape[0] - 2, v.shape[0]
    p_hip = tau_dot = hip = 0.0
    for j in range(nv):
        p_hip += rows[0, j] * q[j]
        tau_dot += rows[1, j] * v[j]
        hip += rows[0, j] * v[j]
        J[0, j] = rows[0, j]
    y[0], y_d[0], eta[0], bias[0] = hip, v_hip, hip - v_hip, 0.0
    tau = (p_hip - p_hip_plus) / v_hip
    td2 = tau_dot * tau_dot
    late = tau > step_time
    for i in range(n):
        if late:
            d, d1, d2 = guard[i], 0.0, 0.0
        else:
            w = coef[6, i] * tau
            c, s, e = np.cos(w), np.sin(w), np.exp(coef[7, i] * tau)
            d = (coef[0, i] * c + coef[3, i] * s) * e + coef[8, i]
            d1 = (coef[1, i] * c + coef[4, i] * s) * e
            d2 = (coef[2, i] * c + coef[5, i] * s) * e
        r = i + 1
        ya = e_dot = 0.0
        for j in range(nv):
            ya += rows[r + 1, j] * q[j]
            Jij = rows[r + 1, j] - d1 * rows[1, j]
            J[r, j] = Jij
            e_dot += Jij * v[j]
        y[r], y_d[r], eta[r] = ya, d, ya - d
        bias[r] = 0.0 - d2 * td2
        eta[n + 1 + i] = e_dot
    return tau, tau_dot


@kernel((_A2, _A2, _F8, _F8, _F8, numba.int64, _F8, _A1), lock=True)
def ideal_point(R, ideal, tau, tau_dot, step_time, base_x, sole_x, x):
    """R(tau), R_dot and the ideal state x at tau from the tables over the step (rows of R: R
    and dR/dtau at the table's phases; rows of ideal: the states), linear between the two
    phases around tau (clipped to the step), the stance sole's x added to the state's base x;
    R_dot = dR/dtau tau_dot within the step, 0 past it (the targets hold)."""
    return _ideal_point(R, ideal, tau, tau_dot, step_time, base_x, sole_x, x)


@_NJIT
def _ideal_point(R, ideal, tau, tau_dot, step_time, base_x, sole_x, x):
    last = ideal.shape[0] - 1
    s = min(max(tau, 0.0), step_time) / step_time * last
    i = min(int(s), last - 1)
    w = s - i
    for j in range(ideal.shape[1]):
        x[j] = ideal[i, j] + w * (ideal[i + 1, j] - ideal[i, j])
    x[base_x] += sole_x
    value = R[0, i] + w * (R[0, i + 1] - R[0, i])
    slope = R[1, i] + w * (R[1, i + 1] - R[1, i])
    return value, slope * tau_dot if 0.0 <= tau <= step_time else 0.0


@kernel((_A2, _A1, _A2, _F8, _F8, _A1, _A1, _A1, _A1, _A1, _A1), lock=True)
def centroidal_momentum(M, bias, J_com, com_x, com_z, q, v, mg, A_k, L, bias_l):
    """The planar centroidal momentum of eqs. 46, 53-54 (angular_momentum.py's module
    docstring) from the snapshot's M, H = bias, J_com and COM, the base (x, z, pitch) leading
    q and v, mg the weight's (x, z): C v of the base rows = H + J_com' m g, A_k = -M_pitch -
    (r_z M_x - r_x M_z), bias_k likewise from C v, L = M_xz v; writes A_k, L and bias_l = (C v)_xz
    and returns (k = A_k v, bias_k)."""
    return _centroidal_momentum(M, bias, J_com, com_x, com_z, q, v, mg, A_k, L, bias_l)


@_NJIT
def _centroidal_momentum(M, bias, J_com, com_x, com_z, q, v, mg, A_k, L, bias_l):
    Cv_x = bias[0] + (mg[0] * J_com[0, 0] + mg[1] * J_com[1, 0])
    Cv_z = bias[1] + (mg[0] * J_com[0, 1] + mg[1] * J_com[1, 1])
    Cv_p = bias[2] + (mg[0] * J_com[0, 2] + mg[1] * J_com[1, 2])
    r_x, r_z = com_x - q[0], com_z - q[1]
    k = L_x = L_z = 0.0
    for j in range(v.shape[0]):
        a = -M[2, j] - (r_z * M[0, j] - r_x * M[1, j])
        A_k[j] = a
        k += a * v[j]
        L_x += M[0, j] * v[j]
        L_z += M[1, j] * v[j]
    L[0], L[1] = L_x, L_z
    bias_l[0], bias_l[1] = Cv_x, Cv_z
    return k, -Cv_p - (r_z * Cv_x - r_x * Cv_z)


@kernel((_A1, _A2, _F8, _F8, _F8, _F8, _A1), lock=True)
def momentum_row(A_k, V, e, bias_k, R_dot, rate, a):
    """The CLF-K row of eq. 59 (angular_momentum.AngularMomentumClf.row) with V = [V_u V_0]
    (eq. 34) and e = k - R: V_k = e^2, a = 2 e A_k V_u, ub = -rate V_k - 2 e (A_k V_0 + bias_k
    - R_dot); writes a, returns (V_k, ub)."""
    nv, nu = V.shape[0], V.shape[1] - 1
    two_e = 2.0 * e
    for j in range(nu):
        s = 0.0
        for m in range(nv):
            s += A_k[m] * V[m, j]
        a[j] = two_e * s
    s = 0.0
    for m in range(nv):
        s += A_k[m] * V[m, nu]
    V_k = e * e
    return V_k, -rate * V_k - two_e * (s + bias_k - R_dot)


PLAN_ARRAYS = ("y", "y_d", "eta", "J", "bias", "A_k", "L", "bias_l")


@_NJIT
def _work_views(work, k, nv):
    """PLAN_ARRAYS as views of `work` (`plan_workspace`) for k outputs and nv velocities: the
    OutputStack's y, y_d, eta, J (k, nv), bias, then the Momentum's A_k, L, bias_l; numpy or
    numba (plan_workspace runs it as Python, plan_tick compiled: one layout)."""
    eta = 2 * k
    J = eta + 2 * k - 1
    bias = J + k * nv
    A_k = bias + k
    L = A_k + nv
    return (
        work[0:k], work[k:eta], work[eta:J], work[J:bias].reshape((k, nv)), work[bias:A_k],
        work[A_k:L], work[L : L + 2], work[L + 2 : L + 4],
    )  # fmt: skip


def plan_workspace(num_outputs: int, nv: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The one flat array `plan_tick` writes (beside the ports) and its views by name
    (PLAN_ARRAYS, `_work_views`)."""
    work = np.zeros(4 * num_outputs - 1 + num_outputs * nv + num_outputs + nv + 4)
    views = _work_views.py_func(work, num_outputs, nv)
    return work, dict(zip(PLAN_ARRAYS, views, strict=True))


PLAN_CONSTANTS = ("params", "rows", "coef", "guard", "R", "ideal")


@_NJIT
def _constant_views(consts, dims, nv, nx):
    """PLAN_CONSTANTS as views of `consts` (`plan_constants`), dims = (n, S, base_x): params
    (5), rows (n + 2, nv), coef (9, n), guard (n), R (2, S), ideal (S, nx); numpy or numba."""
    n, S = dims[0], dims[1]
    rows = 5 + (n + 2) * nv
    coef = rows + 9 * n
    guard = coef + n
    R = guard + 2 * S
    return (
        consts[0:5], consts[5:rows].reshape((n + 2, nv)), consts[rows:coef].reshape((9, n)),
        consts[coef:guard], consts[guard:R].reshape((2, S)),
        consts[R : R + S * nx].reshape((S, nx)),
    )  # fmt: skip


def plan_constants(params, rows, coef, guard, R, ideal, base_x: int):
    """One stance's constants of `plan_tick` in one flat array (one argument, not six), its
    dims (n outputs, S table phases, base_x) and its views by name (PLAN_CONSTANTS): params =
    (p_hip^+, v_hip, step_time, m g_x, m g_z), rows = (c_p; c_p / v_hip; C2), the CWF's
    coefficients, the guard targets, the tables R (R; dR/dtau) and ideal (the states)."""
    parts = [np.asarray(a, dtype=float) for a in (params, rows, coef, guard, R, ideal)]
    consts = np.concatenate([a.ravel() for a in parts])
    dims = np.array([len(guard), R.shape[1], base_x], dtype=np.int64)
    views = _constant_views.py_func(consts, dims, rows.shape[1], ideal.shape[1])
    return consts, dims, dict(zip(PLAN_CONSTANTS, views, strict=True))


@kernel((_A1, _A1, _A2, _A1, _A2, _A1, _C1, _I1, _A1, _C1) + (_A1,) * 4, lock=True)
def plan_tick(
    q, v, M, bias, J_com, com, consts, dims, sole_pose, work, phase, ideal_state, measured,
    desired,
):  # fmt: skip
    """The human task's numbers of one tick at one stance (tasks/human_walking.py's plan):
    phase_outputs, centroidal_momentum and ideal_point in one call, from the stance's
    constants (`plan_constants`) and the sole's pose (x, z, pitch), into the views of `work`
    (`plan_workspace`: the stack's and the momentum's arrays) and the task's ports: phase =
    (tau), ideal_state = the ideal state, measured = (k, L_x, L_z), desired = (R, R_dot).
    Returns (tau, tau_dot, k, bias_k, R, R_dot)."""
    nv = v.shape[0]
    params, rows, coef, guard, R, ideal = _constant_views(consts, dims, nv, ideal_state.shape[0])
    y, y_d, eta, J, bias_y, A_k, L, bias_l = _work_views(work, rows.shape[0] - 1, nv)
    p_hip_plus, v_hip, step_time = params[0], params[1], params[2]
    tau, tau_dot = _phase_outputs(
        q, v, rows, coef, guard, p_hip_plus, v_hip, step_time, y, y_d, eta, J, bias_y
    )
    h, bias_k = _centroidal_momentum(
        M, bias, J_com, com[0], com[1], q, v, params[3:5], A_k, L, bias_l
    )
    R_tau, R_dot = _ideal_point(
        R, ideal, tau, tau_dot, step_time, dims[2], sole_pose[0], ideal_state
    )
    phase[0] = tau
    measured[0], measured[1], measured[2] = h, L[0], L[1]
    desired[0], desired[1] = R_tau, R_dot
    return tau, tau_dot, h, bias_k, R_tau, R_dot


def load() -> None:
    """Compiles (or loads from numba's cache) every kernel here for float64 arrays of any
    layout and locks it (later calls convert their arrays, never compile): compiled.warm_up,
    which the tasks call when they are built (once per process for each kernel)."""
    warm_up()
