"""The solver options the project sets reach OSQP and Clarabel with the types they expect.

Drake checks option names and types at solve time, and how a Python value binds changed between
the supported Drakes (drake 1.58 stores a bool as a double, which Clarabel and OSQP reject).
These tests run on whichever Drake is installed: CI runs them on the oldest and the newest.
"""

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfQpConfig, solver_options
from drake_biped.control.qp import (
    MATHEMATICAL_PROGRAM_SOLVERS,
    SOLVER_DEFAULTS,
    ParametricQp,
    make_solver,
)

# Every option set the project's QPs use: the solver defaults alone (the LIPM-MPC) and the
# CLF-QP's and unified QP's, with and without Clarabel's iterative refinement.
PROJECT_OPTION_SETS = []
for _solver in MATHEMATICAL_PROGRAM_SOLVERS:
    for _refinement in (False, True):
        _options = solver_options(ClfQpConfig(solver=_solver, clarabel_refinement=_refinement))
        for _case in ((_solver, _options), (_solver, {})):
            if _case not in PROJECT_OPTION_SETS:
                PROJECT_OPTION_SETS.append(_case)


def small_qp(solver: str, options: dict | None = None) -> ParametricQp:
    """min 1/2 x' diag(1, 2) x - x1  s.t.  x0 + x1 <= 0.5,  x0 = x1  ->  x = (0.25, 0.25)."""
    qp = ParametricQp(2, 1, 1, solver, solver_options=options)
    qp.update(
        np.diag([1.0, 2.0]),
        np.array([0.0, -1.0]),
        np.array([[1.0, 1.0]]),
        np.array([-np.inf]),
        np.array([0.5]),
        np.array([[1.0, -1.0]]),
        np.array([0.0]),
    )
    return qp


OPTION_SET_IDS = [
    f"{solver}-{'-'.join(options) or 'defaults'}" for solver, options in PROJECT_OPTION_SETS
]


@pytest.mark.parametrize("solver, options", PROJECT_OPTION_SETS, ids=OPTION_SET_IDS)
def test_the_project_options_solve(solver, options):
    result = small_qp(solver, options).solve()
    assert result.ok, result.status
    np.testing.assert_allclose(result.x, [0.25, 0.25], atol=1e-6)


@pytest.mark.parametrize("solver, options", PROJECT_OPTION_SETS, ids=OPTION_SET_IDS)
def test_option_values_are_ints_or_floats_never_bools(solver, options):
    _, stored = make_solver(solver, options)
    values = next(iter(stored.options.values()), {})
    assert set(values) == set(SOLVER_DEFAULTS[solver]) | set(options)
    for key, value in values.items():
        assert type(value) in (int, float), f"{solver} option {key}={value!r}"
        if isinstance(SOLVER_DEFAULTS[solver].get(key, options.get(key)), int):
            assert type(value) is int, f"{solver} option {key}={value!r} must stay an int"


@pytest.mark.parametrize(
    "solver, flag", [("clarabel", "iterative_refinement_enable"), ("osqp", "polishing")]
)
def test_a_bool_option_is_passed_as_an_int(solver, flag):
    _, stored = make_solver(solver, {flag: False})
    value = next(iter(stored.options.values()))[flag]
    assert type(value) is int and value == 0
    assert small_qp(solver, {flag: False}).solve().ok  # drake 1.58 fails on a double here


@pytest.mark.parametrize("solver", MATHEMATICAL_PROGRAM_SOLVERS)
def test_options_reach_the_solver(solver):
    result = small_qp(solver, {"max_iter": 2}).solve()
    assert not result.ok
    assert result.status == "kIterationLimit"
    assert result.iterations == 2


def test_osqp_runs_with_the_project_tolerances():
    """SOLVER_DEFAULTS' tighter eps take OSQP more iterations than its own defaults."""
    from pydrake.solvers import OsqpSolver

    qp = small_qp("osqp")
    plain = OsqpSolver().Solve(qp.prog)
    assert qp.solve().iterations > plain.get_solver_details().iter


@pytest.mark.parametrize("solver", MATHEMATICAL_PROGRAM_SOLVERS)
def test_a_misspelled_option_fails_loudly(solver):
    """Drake rejects unknown names, so a renamed option cannot be silently ignored."""
    with pytest.raises(RuntimeError, match="not recognized"):
        small_qp(solver, {"polish": 1}).solve()
