"""The incremental unified QP (control/unified_qp.py) gives build_mpc_problem's numbers: the
cached ZMP bounds of the horizon at every tick of a walk, the gradient map for both MPC costs,
the compiled reference and rows (control/compiled_unified.py)."""

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.compiled_unified import desired_zmp_at
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.unified_qp import (
    UnifiedQp,
    _gradient_map,
    _Horizon,
    _zmp_coordinates,
    reference_table,
)
from drake_biped.planning.lipm_mpc_problem import MpcConfig, MpcStructure, build_mpc_problem


def test_the_cached_bounds_are_zmp_bounds_over_at_every_tick(four_steps):
    structure = MpcStructure(MpcConfig(com_height=0.6))
    horizon = _Horizon(structure, four_steps)
    recomputed, t_end = 0, four_steps.phases[-1].t_start + 1.0
    for k in range(int(t_end / 0.001)):
        t = k * 0.001
        before = horizon._valid
        lo, hi = horizon.bounds(t)
        recomputed += horizon._valid != before
        want = build_mpc_problem(structure, four_steps, t, np.zeros(3))
        np.testing.assert_array_equal(lo, want.zmp_lo, err_msg=f"t = {t}")
        np.testing.assert_array_equal(hi, want.zmp_hi, err_msg=f"t = {t}")
    # recomputed only near phase boundaries: far fewer times than there are ticks
    assert 0 < recomputed < 0.2 * t_end / 0.001


@pytest.mark.parametrize("cost", ["eq36", "source"])
def test_the_gradient_map_gives_build_mpc_problems_gradient(four_steps, cost):
    structure = MpcStructure(MpcConfig(com_height=0.6, cost=cost))
    T_inv = _zmp_coordinates(structure, structure.config.w_goal)[0]
    K = _gradient_map(structure, np.ascontiguousarray(T_inv.T))
    n = structure.config.horizon_steps
    rng = np.random.default_rng(0)
    for t in (0.3, 1.1, 2.0, 3.7):
        x0 = rng.normal(scale=[0.05, 0.2, 0.05])
        mpc = build_mpc_problem(structure, four_steps, t, x0)
        f_y = K @ np.concatenate([x0, mpc.zmp_goal, [mpc.com_goal]])
        want = T_inv.T @ mpc.f
        np.testing.assert_allclose(f_y, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
        assert len(f_y) == n


def test_the_compiled_reference_is_desired_zmp_bit_for_bit(four_steps):
    """compiled_unified.desired_zmp_at on reference_table: GaitSchedule.desired_zmp's numbers,
    before the first phase, inside every phase (smoothsteps and holds) and past the end."""
    structure = MpcStructure(MpcConfig(com_height=0.6))
    offsets = structure._ref_offsets
    table = reference_table(four_steps)
    out = np.empty(len(offsets))
    for t in np.arange(-0.5, four_steps.phases[-1].t_start + 1.0, 0.0037):
        desired_zmp_at(float(t), offsets, *table, out)
        np.testing.assert_array_equal(out, four_steps.desired_zmp(t + offsets), err_msg=f"t = {t}")


@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
@pytest.mark.parametrize("cost", ["eq36", "source"])
def test_the_compiled_rows_are_build_mpc_problems(robot, standing, cost, terminal):
    """UnifiedQp.assemble's MPC block and synthesis row (compiled_unified.unified_rows) against
    build_mpc_problem's numbers in the solver's coordinates and the synthesis worked out in
    numpy, for both costs and both kinds of equality rows, in double and single support."""
    snap, schedule = standing
    mpc_config = MpcConfig(com_height=float(snap.com[1]), cost=cost, terminal_constraints=terminal)
    clf_config = ClfQpConfig(zmp_back=-0.035, zmp_front=0.135, torque_limit=30.0)
    qp = UnifiedQp(clf_config, robot.B, mpc_config, schedule, 0.001)
    T_inv = _zmp_coordinates(qp.structure, mpc_config.w_goal)[0]
    for stance, t in ((BOTH, 0.5), (("left",), 2.0)):
        builder = OutputBuilder(robot, snap).com_z((snap.com[1], 0.0, 0.0))
        builder.torso_pitch((0.0, 0.0, 0.0))
        if stance != BOTH:
            builder.sole("right", snap.soles["right"].pose, np.zeros(3), np.zeros(3))
        zmp_state = float(snap.com[0]) + 0.01
        blocks = qp.assemble(snap, ClfProblem(stance, builder.build()), t, zmp_state)
        J_x = snap.J_com[0]
        x0 = np.array([snap.com[0], J_x @ snap.v, zmp_state])
        np.testing.assert_array_equal(blocks.x0, x0)
        mpc = build_mpc_problem(qp.structure, schedule, t, x0)
        m, y, k = len(blocks.clf.lb), qp.layout["y"], qp.structure.num_eq
        close = {"rtol": 1e-12, "atol": 1e-14}
        np.testing.assert_allclose(blocks.lb[m : m + qp.N], mpc.lb, **close)
        np.testing.assert_allclose(blocks.ub[m : m + qp.N], mpc.ub, **close)
        f_y = T_inv.T @ mpc.f
        np.testing.assert_allclose(blocks.f[y], f_y, rtol=1e-12, atol=1e-12 * np.max(abs(f_y)))
        np.testing.assert_allclose(blocks.b_eq[:k], mpc.b_eq, **close)
        V = blocks.clf.dynamics.V
        omega2 = mpc_config.omega**2
        np.testing.assert_allclose(blocks.A_eq[-1, : qp.nu], J_x @ V[:, :-1] / omega2, **close)
        b = snap.com[0] - zmp_state - (J_x @ V[:, -1] + snap.com_Jdot_v[0]) / omega2
        assert blocks.b_eq[-1] == pytest.approx(b, rel=1e-12, abs=1e-14)
        # the CLF-QP's torque columns and slack costs, embedded as they are
        nu, col = qp.nu, qp.layout.index("delta")
        np.testing.assert_array_equal(blocks.H[:nu, :nu], blocks.clf.H[:nu, :nu])
        np.testing.assert_array_equal(blocks.A[:m, :nu], blocks.clf.A[:, :nu])
        np.testing.assert_array_equal(blocks.lb[:m], blocks.clf.lb)
        assert blocks.H[col, col] == blocks.clf.H[nu, nu] and blocks.f[col] == blocks.clf.f[nu]
