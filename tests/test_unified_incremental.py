"""The incremental unified QP (control/unified_qp.py) gives build_mpc_problem's numbers: the
cached ZMP bounds of the horizon at every tick of a walk, the gradient map for both MPC costs."""

import numpy as np
import pytest

from drake_biped.control.unified_qp import _gradient_map, _Horizon, _zmp_coordinates
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc_problem import MpcConfig, MpcStructure, build_mpc_problem


@pytest.fixture(scope="module")
def schedule():
    return GaitSchedule(GaitConfig(num_steps=4, zmp_back=-0.035, zmp_front=0.135), -0.02, 0.02)


def test_the_cached_bounds_are_zmp_bounds_over_at_every_tick(schedule):
    structure = MpcStructure(MpcConfig(com_height=0.6))
    horizon = _Horizon(structure, schedule)
    recomputed, t_end = 0, schedule.phases[-1].t_start + 1.0
    for k in range(int(t_end / 0.001)):
        t = k * 0.001
        before = horizon._valid
        lo, hi = horizon.bounds(t)
        recomputed += horizon._valid != before
        want = build_mpc_problem(structure, schedule, t, np.zeros(3))
        np.testing.assert_array_equal(lo, want.zmp_lo, err_msg=f"t = {t}")
        np.testing.assert_array_equal(hi, want.zmp_hi, err_msg=f"t = {t}")
    # recomputed only near phase boundaries: far fewer times than there are ticks
    assert 0 < recomputed < 0.2 * t_end / 0.001


@pytest.mark.parametrize("cost", ["eq36", "source"])
def test_the_gradient_map_gives_build_mpc_problems_gradient(schedule, cost):
    structure = MpcStructure(MpcConfig(com_height=0.6, cost=cost))
    T_inv = _zmp_coordinates(structure, structure.config.w_goal)[0]
    K = _gradient_map(structure, np.ascontiguousarray(T_inv.T))
    n = structure.config.horizon_steps
    rng = np.random.default_rng(0)
    for t in (0.3, 1.1, 2.0, 3.7):
        x0 = rng.normal(scale=[0.05, 0.2, 0.05])
        mpc = build_mpc_problem(structure, schedule, t, x0)
        f_y = K @ np.concatenate([x0, mpc.zmp_goal, [mpc.com_goal]])
        want = T_inv.T @ mpc.f
        np.testing.assert_allclose(f_y, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
        assert len(f_y) == n
