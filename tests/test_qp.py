import numpy as np
import pytest

from drake_biped.control import tick_kernels
from drake_biped.control.qp import ParametricQp, QpDimensionError, all_finite


@pytest.mark.parametrize("solver", ["daqp", "osqp", "clarabel"])
def test_solves_and_updates_in_place(solver):
    qp = ParametricQp(2, 1, 1, solver)
    assert qp.solver_status is None  # (before any solve: studies read it after each)
    # min 1/2 |x|^2 - x1  s.t.  x0 + x1 <= 0.5,  x0 = x1  ->  x = (0.25, 0.25)
    qp.update(
        np.eye(2),
        np.array([0.0, -1.0]),
        np.array([[1.0, 1.0]]),
        np.array([-np.inf]),
        np.array([0.5]),
        np.array([[1.0, -1.0]]),
        np.array([0.0]),
    )
    result = qp.solve()
    assert result.ok
    np.testing.assert_allclose(result.x, [0.25, 0.25], atol=1e-5)
    qp.update(
        np.eye(2),
        np.array([0.0, -1.0]),
        np.array([[1.0, 1.0]]),
        np.array([-np.inf]),
        np.array([4.0]),
        np.array([[1.0, -1.0]]),
        np.array([0.0]),
    )
    np.testing.assert_allclose(qp.solve().x, [0.5, 0.5], atol=1e-5)
    if solver != "daqp":  # DAQP solves the arrays directly: no program
        assert len(qp.prog.GetAllConstraints()) == 2  # updated, not added
        assert qp.solver_status is not None  # the last solve's own status
    else:
        assert qp.solver_status is None


@pytest.mark.parametrize("solver", ["daqp", "osqp", "clarabel"])
def test_infeasible_is_reported(solver):
    qp = ParametricQp(1, 2, 0, solver, fallback=None)
    qp.update(
        np.eye(1),
        np.zeros(1),
        np.array([[1.0], [1.0]]),
        np.array([1.0, -np.inf]),
        np.array([np.inf, 0.0]),
    )
    result = qp.solve()
    assert not result.ok
    assert "Infeasible" in result.status


def test_bad_shapes_and_solver():
    qp = ParametricQp(2, 1, 0)
    with pytest.raises(QpDimensionError, match="H has shape"):
        qp.update(np.eye(3), np.zeros(2), np.zeros((1, 2)), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match="unknown QP solver 'gurobi'"):
        ParametricQp(2, 1, 0, "gurobi")


@pytest.mark.parametrize("solver", ["daqp", "osqp", "clarabel"])
@pytest.mark.parametrize("scale", [False, True])
def test_without_equalities_each_update_is_solved_as_by_a_new_program(solver, scale):
    """Clarabel's program unscaled takes the caller's arrays straight (`update`'s direct path):
    every update must reach its bindings, as a program built for those numbers solves them."""
    rng = np.random.default_rng(3)
    kept = ParametricQp(3, 4, 0, solver, fallback=None, scale=scale)
    for _ in range(3):
        L = rng.standard_normal((3, 3))
        H, f = L @ L.T + np.eye(3), rng.standard_normal(3)
        A = rng.standard_normal((4, 3))
        lb, ub = np.array([-1.0, -np.inf, -0.5, 0.0]), np.array([1.0, 0.2, np.inf, 0.0])
        kept.update(H, f, A, lb, ub)
        fresh = ParametricQp(3, 4, 0, solver, fallback=None, scale=scale)
        fresh.update(H, f, A, lb, ub)
        got, want = kept.solve(), fresh.solve()
        assert got.ok and want.ok and got.status == "kSolutionFound"
        np.testing.assert_allclose(got.x, want.x, atol=1e-6)
        assert got.iterations > 0 and 0.0 < got.solve_time <= got.wall_time
    if solver == "clarabel":
        assert kept.solver_status == "Solved"
    elif solver == "osqp":
        assert kept.solver_status in (1, 2)  # OSQP's status_val: solved (inaccurate)


def test_all_finite_flags_nan_and_inf_anywhere():
    """qp's finite check is the controller's compiled one (tick_kernels.all_finite)."""
    assert all_finite is tick_kernels.all_finite
    assert all_finite(np.array([1.0, -2.0, 0.0]))
    assert all_finite(np.array([1e308, 1e308]))  # finite entries: no sum to overflow
    for bad in (np.nan, np.inf, -np.inf):
        for i in range(3):
            x = np.array([1.0, 2.0, 3.0])
            x[i] = bad
            assert not all_finite(x)
