"""The unified QP's tick (eq. 37) beside the CLF-QP's, compiled (numba, `cache=True`, as
compiled.py): the MPC block's rows and gradient, the CLF-QP's torque columns copied in, the
synthesis row, and the solution's split and bound check.

Why compiled: the unified QP's MPC block is a handful of small products (an N x (N + 4)
gradient map, N x 3 free responses, the schedule's reference over the horizon and the DCM tail)
that numpy spent in many calls of about a microsecond each; one compiled call each way does
them (diagrams/studies/tick_pieces_ab.py measured it: README "Timing", "The unified QP's tick
compiled"). The math is unified_qp.py's (UnifiedQp.assemble says what each entry is);
sums run in index order, so the QP data match numpy's to rounding
(tests/test_tick_reference.py), and the reference is GaitSchedule.desired_zmp's arithmetic,
bit for bit (tests/test_unified_incremental.py).
"""

from __future__ import annotations

import numba
import numpy as np

from drake_biped.control.compiled import _NJIT, array, kernel

# The call sites' argument types (compiled.warm_up compiles or loads these before the first
# tick): the solver's and the QP's arrays are C-ordered, the dynamics [V_u V_0] a view of the
# KKT solution's rows (layout "A"); the snapshot's terms come as floats and a C-ordered row.
_F8, _B1 = numba.float64, numba.boolean
_C1, _C2, _A2, _I8 = array(1), array(2), array(2, "A"), array(1, dtype=numba.int64)


@_NJIT
def desired_zmp_at(t, offsets, starts, durations, zmp_ends, out):
    """out[k] = GaitSchedule.desired_zmp(t + offsets[k]): the phase of each time (the last
    start at or before it, the first phase before the first start), then the smoothstep from
    zmp_ends[i] to zmp_ends[i + 1] over the phase (gait.py's arithmetic, clipped to [0, 1])."""
    last = starts.shape[0] - 1
    for k in range(offsets.shape[0]):
        tk = t + offsets[k]
        lo, hi = 0, last + 1  # np.searchsorted(starts, tk, side="right") - 1, clipped
        while lo < hi:
            mid = (lo + hi) // 2
            if starts[mid] <= tk:
                lo = mid + 1
            else:
                hi = mid
        i = min(max(lo - 1, 0), last)
        s = min(max((tk - starts[i]) / durations[i], 0.0), 1.0)
        z0 = zmp_ends[i]
        out[k] = z0 + (zmp_ends[i + 1] - z0) * (s * s * (3.0 - 2.0 * s))


@kernel(
    (_C2, _C1, _C2, _C1, _C1, _I8, _I8, _F8, _C1, _C1, _F8, _A2, _F8, _F8, _F8)
    + (_C1,) * 4
    + (_C2, _C2, _C1, _F8, _B1)
    + (_C1, _C1, _C2, _C1, _C2, _C1, _C1, _C2)
    + (_C1,) * 5
)
def unified_rows(
    clf_H, clf_f, clf_A, clf_lb, clf_ub, here, there,
    x_c, J_x, v, jdot_v_x, V, t, zmp_state, omega2,
    ref_offsets, starts, durations, zmp_ends, X0, K, tail_weights, discount, terminal,
    zmp_lo, zmp_hi, H, f, A, lb, ub, A_eq, b_eq, x0, zmp_offset, refs, g,
):  # fmt: skip
    """The unified QP's coefficients of one tick into its kept arrays (UnifiedQp.assemble):

    - the CLF-QP's torque columns (H, f, A, lb, ub of its rows, which come first) and its
      slacks' costs (the diagonal entries `there` of its H go to `here`);
    - the MPC's initial state x0 = [x_c, J_x v, x_z0] (J_x: the COM x row of J_com, jdot_v_x
      its Jdot v) and the references refs = x_z^goal at
      t + ref_offsets (the horizon's N, then the DCM tail's);
    - X0 = [A_z; dcm_x0; zeta_x0] (N + 2, 3): zmp_offset = A_z x0, the ZMP rows' bounds
      zmp_lo/hi - zmp_offset (eq. 28, on y = B_z U), the equalities' b_eq (r = 0, or the
      terminal rows when `terminal`);
    - the gradient f_y = K [x0; zmp_goal; com_goal] (unified_qp._gradient_map);
    - the synthesis row (eq. 37, last; eq. 25): A_eq[-1, :nu] = J_x V_u / omega^2,
      b_eq[-1] = x_c - x_z0 - (J_x V_0 + Jdot_v_x) / omega^2 (V = [V_u V_0]).

    g (N + 4,) is scratch; the MPC's columns y start at nu, its ZMP rows after the CLF-QP's."""
    nu, m = V.shape[1] - 1, clf_A.shape[0]
    n, nv = zmp_lo.shape[0], V.shape[0]
    for i in range(nu):
        for j in range(nu):
            H[i, j] = clf_H[i, j]
        f[i] = clf_f[i]
    for k in range(here.shape[0]):
        H[here[k], here[k]] = clf_H[there[k], there[k]]
        f[here[k]] = clf_f[there[k]]
    for i in range(m):
        for j in range(nu):
            A[i, j] = clf_A[i, j]
        lb[i], ub[i] = clf_lb[i], clf_ub[i]

    jx_v = 0.0
    for i in range(nv):
        jx_v += J_x[i] * v[i]
    x0[0], x0[1], x0[2] = x_c, jx_v, zmp_state
    desired_zmp_at(t, ref_offsets, starts, durations, zmp_ends, refs)
    com_goal = refs[n - 1]
    for i in range(n):
        zmp_offset[i] = X0[i, 0] * x0[0] + X0[i, 1] * x0[1] + X0[i, 2] * x0[2]
        lb[m + i] = zmp_lo[i] - zmp_offset[i]  # lb <= B_z U = y <= ub
        ub[m + i] = zmp_hi[i] - zmp_offset[i]
    g[0], g[1], g[2], g[n + 3] = x0[0], x0[1], x0[2], com_goal
    for i in range(n):
        g[3 + i] = refs[i]
    for i in range(n):
        s = 0.0
        for j in range(g.shape[0]):
            s += K[i, j] * g[j]
        f[nu + i] = s
    dcm = X0[n, 0] * x0[0] + X0[n, 1] * x0[1] + X0[n, 2] * x0[2]
    if terminal:
        b_eq[0] = discount * com_goal - dcm
        b_eq[1] = com_goal - (X0[n + 1, 0] * x0[0] + X0[n + 1, 1] * x0[1] + X0[n + 1, 2] * x0[2])
    else:  # -dcm_offset, the tail's DCM discounted
        tail = 0.0
        for k in range(tail_weights.shape[0]):
            tail += tail_weights[k] * refs[n + k]
        b_eq[0] = -(dcm - discount * tail)

    last = A_eq.shape[0] - 1
    for j in range(nu + 1):
        s = 0.0
        for i in range(nv):
            s += J_x[i] * V[i, j]
        if j < nu:
            A_eq[last, j] = s / omega2
        else:
            b_eq[last] = x_c - zmp_state - (s + jdot_v_x) / omega2


@kernel((_C1, _C2, _C1, _C1, _C1, _F8, _A2, _C1, _F8, _C1))
def unified_split(x, T_inv, zmp_offset, zmp_lo, zmp_hi, tol, V, J_x, jdot_v_x, U):
    """A solution's MPC part and checks (UnifiedQp.solution): U = B_z^-1 y (y the N columns
    after the nu torques); returns (x finite, the predicted ZMP zmp_offset + y inside
    [zmp_lo - tol, zmp_hi + tol] (eq. 28), the full model's COM x acceleration
    J_x (V_u u + V_0) + Jdot_v_x)."""
    nu, n, nv = V.shape[1] - 1, U.shape[0], V.shape[0]
    finite = True
    for i in range(x.shape[0]):
        finite = finite and np.isfinite(x[i])
    inside = True
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += T_inv[i, j] * x[nu + j]
        U[i] = s
        X_z = zmp_offset[i] + x[nu + i]
        inside = inside and X_z >= zmp_lo[i] - tol and X_z <= zmp_hi[i] + tol
    accel = 0.0
    for i in range(nv):
        v_dot = 0.0
        for j in range(nu):
            v_dot += V[i, j] * x[j]
        accel += J_x[i] * (v_dot + V[i, nu])
    return finite, inside, accel + jdot_v_x


@kernel(
    (_F8, _F8, _F8, _B1, _F8, _C1, _C1, _C1, _C1, _C1, _C2, _F8, _F8, _F8, _F8, _B1, numba.int64)
    + (_C2, _C2, _C2, _C2, _C2, _C2, numba.int64)
)
def grid_maps(
    tau, dt, omega, euler, discount_rest, r_xi, r_zeta, base_xi, base_zeta, first, K_free,
    w_goal, w1, h00, lead, terminal, lift, T_inv, X0, K, T, H, A_eq, y0,
):  # fmt: skip
    """The unified QP's maps with the MPC's first sample tau long (UnifiedQp, `on_grid`):
    tau enters through the LIPM's transition A(tau), B(tau) alone (lipm.discrete_lipm's
    closed forms; MpcStructure.first_sample), each map a small product of it:

    - X0's rows n, n + 1: lam^-N xi_N's and zeta_N's free response, d(tau) r_xi A(tau) and
      r_zeta A(tau) (r = c A^{N-1}; d(tau) = discount_rest / lam(tau), discount_rest
      lam^-(N-1));
    - in y = B_z(tau) U, U = T(tau) y, T(tau) = B_z^-1 with its first row scaled by dT / tau:
      the rows of r = 0 and zeta_N, d(tau) (base_xi + (r_xi B(tau)) / tau first) and
      base_zeta + (r_zeta B(tau)) / tau first (base: samples 2..N's part, first: dT T_inv's
      first row), into A_eq's row 0, row 1 (terminal) and `lift` (>= 0: the lifted COM goal);
    - the gradient map's x0 and COM-goal columns: K_free's plus 2 w_goal zeta_y (zeta_N's free
      response, -1) (unified_qp._gradient_map's goal part);
    - T(tau)'s first row, the synthesis row's y columns lead T(tau)[0] (eq. 37), and
      H[y0, y0] = h00 + 2 w1 T_inv[0, 0]^2 (dT / tau - 1) (eq. 36's w1 u_0^2, weighted by the
      first sample's share tau / dT (build_mpc_problem), in y).

    Returns d(tau), the discount of r's right-hand side."""
    if euler:  # eq. 26
        a00, a01, a02, a10, a11, a12 = 1.0, tau, 0.0, omega * omega * tau, 1.0, -omega * omega * tau
        b0, b1, b2 = 0.0, 0.0, tau
    else:  # the zero-order hold
        ch, sh = np.cosh(omega * tau), np.sinh(omega * tau)
        a00, a01, a02, a10, a11, a12 = ch, sh / omega, 1.0 - ch, omega * sh, ch, -omega * sh
        b0, b1, b2 = tau - sh / omega, 1.0 - ch, tau
    n = first.shape[0]
    d = discount_rest / (a00 + a01 * omega)
    X0[n, 0] = d * (r_xi[0] * a00 + r_xi[1] * a10)
    X0[n, 1] = d * (r_xi[0] * a01 + r_xi[1] * a11)
    X0[n, 2] = d * (r_xi[0] * a02 + r_xi[1] * a12 + r_xi[2])
    z0 = r_zeta[0] * a00 + r_zeta[1] * a10
    z1 = r_zeta[0] * a01 + r_zeta[1] * a11
    z2 = r_zeta[0] * a02 + r_zeta[1] * a12 + r_zeta[2]
    X0[n + 1, 0], X0[n + 1, 1], X0[n + 1, 2] = z0, z1, z2
    a_xi = (r_xi[0] * b0 + r_xi[1] * b1 + r_xi[2] * b2) / tau
    a_zeta = (r_zeta[0] * b0 + r_zeta[1] * b1 + r_zeta[2] * b2) / tau
    scale = dt / tau
    last = A_eq.shape[0] - 1
    for j in range(n):
        A_eq[0, y0 + j] = d * (base_xi[j] + a_xi * first[j])
        zeta_y = base_zeta[j] + a_zeta * first[j]
        if terminal:
            A_eq[1, y0 + j] = zeta_y
        if lift >= 0:
            A_eq[lift, y0 + j] = zeta_y
        g = 2.0 * w_goal * zeta_y
        K[j, 0] = K_free[j, 0] + g * z0
        K[j, 1] = K_free[j, 1] + g * z1
        K[j, 2] = K_free[j, 2] + g * z2
        K[j, n + 3] = K_free[j, n + 3] - g
        T[0, j] = scale * T_inv[0, j]
        A_eq[last, y0 + j] = lead * T[0, j]
    # w1 (tau / dT) u_0^2 with u_0 = T(tau)[0, 0] y_0 = scale T_inv[0, 0] y_0
    H[y0, y0] = h00 + 2.0 * w1 * T_inv[0, 0] * T_inv[0, 0] * (scale - 1.0)
    return d
