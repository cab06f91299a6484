"""The DAQP backend against MathematicalProgram + Clarabel on QPs recorded from the closed loop
(tests/data/qp_snapshots.npz: `python -m drake_biped.bench.qp_backends
tests/data/qp_snapshots.npz`, every 25th QP of the stand, the ZMP walk and the unified QP), its
warm start and its fallback."""

from pathlib import Path

import numpy as np
import pytest

from drake_biped.bench.qp_backends import load_qps
from drake_biped.control import qp as qp_module
from drake_biped.control.qp import ParametricQp

SNAPSHOTS = load_qps(Path(__file__).parent / "data" / "qp_snapshots.npz")


def program(qp, solver, **kwargs) -> ParametricQp:
    p = ParametricQp(*qp.key(), solver=solver, **kwargs)
    p.update(*qp.update_args())
    return p


def test_the_snapshots_cover_every_qp_shape():
    shapes = {qp.key() for qp in SNAPSHOTS}
    assert {(7, 14, 0), (7, 20, 0)} <= shapes  # the CLF-QP: single and double support
    assert any(n > 30 and n_eq > 0 for n, _, n_eq in shapes)  # the unified QP


def test_daqp_agrees_with_clarabel_on_the_recorded_qps():
    """Same optimum (objective to 1e-6, relative) and feasible; the torques themselves may
    differ along directions the 1e-6 torque regularization barely prices."""
    for i, qp in enumerate(SNAPSHOTS):
        daqp = program(qp, "daqp", fallback=None).solve()
        clarabel = program(qp, "clarabel", solver_options={"iterative_refinement_enable": 1})
        reference = clarabel.solve()
        assert daqp.ok and reference.ok, (i, daqp.status, reference.status)
        J, J_ref = qp.objective(daqp.x), qp.objective(reference.x)
        assert abs(J - J_ref) <= 1e-6 * max(1.0, abs(J_ref)), (i, J, J_ref)
        assert qp.violation(daqp.x) <= 1e-7, i


def _solved_in_order(solver: str, **kwargs) -> list:
    """Each snapshot solved by `solver`, one program per shape, each warm-started from the
    previous snapshot's solution of its shape (as a controller from its last tick's)."""
    programs, last, results = {}, {}, []
    for qp in SNAPSHOTS:
        p = programs.get(qp.key())
        if p is None:
            p = programs[qp.key()] = ParametricQp(*qp.key(), solver=solver, fallback=None, **kwargs)
        p.update(*qp.update_args())
        results.append(p.solve(last.get(qp.key())))
        if results[-1].ok:
            last[qp.key()] = results[-1].x
    return results


def _exact(qp) -> np.ndarray:
    """DAQP's active-set solution from a cold start: exact to rounding."""
    return program(qp, "daqp", fallback=None).solve(np.full(qp.key()[0], np.nan)).x


def _assert_near_the_exact_optima(results: list, objective_tol: float, violation_tol: float):
    """Each of `results` (`_solved_in_order`'s) solved, its objective within `objective_tol`
    (relative) of the exact optimum's (`_exact`), its rows violated by `violation_tol` at most."""
    for i, (qp, result) in enumerate(zip(SNAPSHOTS, results, strict=True)):
        assert result.ok, (i, result.status)
        J, J_exact = qp.objective(result.x), qp.objective(_exact(qp))
        assert abs(J - J_exact) <= objective_tol * max(1.0, abs(J_exact)), (i, J, J_exact)
        assert qp.violation(result.x) <= violation_tol, i


def test_clarabel_on_the_scaled_qps_reaches_its_gap_tolerance():
    """The opt-in scaled Clarabel (scale=True: the QP scaled by `equilibrate`, Clarabel's own
    scaling off, no iterative refinement: the CLF-QP's options) lands within its gap tolerance
    (1e-8, relative) of the exact optimum and feasible on every recorded QP."""
    results = _solved_in_order(
        "clarabel", solver_options={"iterative_refinement_enable": 0}, scale=True
    )
    _assert_near_the_exact_optima(results, 1e-8, 1e-9)


def test_osqp_solves_every_scaled_qp():
    """Scaled (`equilibrate`), OSQP solves every recorded QP warm-started in order (unscaled it
    failed 13 of them), to its tolerances (1e-6, SOLVER_DEFAULTS) on the objective and the
    constraints, within a factor 10 (objective) and 100 (the rows, scaled back to the caller's
    units)."""
    _assert_near_the_exact_optima(_solved_in_order("osqp"), 1e-5, 1e-4)


def test_daqp_solves_the_scaled_qps_in_few_iterations():
    """Unscaled, the CLF-QP's Hessian (2e-6 to 4e8 on its diagonal) took DAQP to its iteration
    limit; `equilibrate` makes each recorded QP a few active-set changes from a cold start."""
    iterations = [program(qp, "daqp", fallback=None).solve().iterations for qp in SNAPSHOTS]
    assert max(iterations) <= 20 and np.median(iterations) <= 5


def test_daqp_agrees_with_osqp_and_clarabel_on_a_small_qp():
    """min 1/2 |x|^2 - x1 s.t. x0 + x1 <= 0.5, x0 = x1 -> (0.25, 0.25), all three backends."""
    for solver in qp_module.QP_SOLVERS:
        qp = ParametricQp(2, 1, 1, solver)
        qp.update(
            np.eye(2), np.array([0.0, -1.0]), np.array([[1.0, 1.0]]), np.array([-np.inf]),
            np.array([0.5]), np.array([[1.0, -1.0]]), np.array([0.0]),
        )  # fmt: skip
        result = qp.solve()
        assert result.ok and not result.fallback, (solver, result.status)
        np.testing.assert_allclose(result.x, [0.25, 0.25], atol=1e-5)


@pytest.mark.parametrize("scale", [True, False])
def test_every_backend_answers_in_the_callers_units(scale):
    """min 1/2 (x0^2 + 100 x1^2) - 20 x1 s.t. 2 x0 + 4 x1 <= 1, 3 x0 = 3 x1 -> (1/6, 1/6) (the
    row active; 20/101 without it). Scaled (d = (1, 0.1), the rows' norms 2.06 and 3.04) or
    not, every backend returns the caller's x, cold or warm-started."""
    for solver in qp_module.QP_SOLVERS:
        qp = ParametricQp(2, 1, 1, solver, scale=scale)
        qp.update(
            np.diag([1.0, 100.0]), np.array([0.0, -20.0]), np.array([[2.0, 4.0]]),
            np.array([-np.inf]), np.array([1.0]), np.array([[3.0, -3.0]]), np.array([0.0]),
        )  # fmt: skip
        for guess in (None, np.array([1 / 6, 1 / 6])):
            result = qp.solve(guess)
            assert result.ok and not result.fallback, (solver, result.status)
            np.testing.assert_allclose(result.x, [1 / 6, 1 / 6], atol=1e-6)


def test_warm_start_does_not_change_the_solution():
    """Started from the previous snapshot's solution (the last tick's active set) or cold,
    DAQP lands on the same point, in fewer or as many iterations."""
    fewer = 0
    previous = {}
    for qp in SNAPSHOTS:
        cold = program(qp, "daqp", fallback=None)
        cold_result = cold.solve(np.zeros(qp.key()[0]) * np.nan)  # no primal start
        warm_start = previous.get(qp.key())
        if warm_start is not None:
            warm_result = program(qp, "daqp", fallback=None).solve(warm_start)
            assert warm_result.ok
            np.testing.assert_allclose(warm_result.x, cold_result.x, rtol=1e-7, atol=1e-6)
            fewer += warm_result.iterations <= cold_result.iterations
        previous[qp.key()] = cold_result.x
    assert fewer >= 0.8 * (len(SNAPSHOTS) - len(previous))


def test_an_iteration_limit_falls_back_to_clarabel_and_is_counted():
    qp = next(q for q in SNAPSHOTS if q.key() == (7, 20, 0))
    limited = program(qp, "daqp", solver_options={"iter_limit": 1})
    result = limited.solve(np.zeros(7) * np.nan)
    assert result.fallback and result.ok, result.status
    assert result.status.startswith("daqp iteration limit; clarabel: kSolutionFound")
    assert limited.num_fallbacks == 1
    reference = program(qp, "clarabel").solve()
    np.testing.assert_allclose(result.x, reference.x)
    # Without a fallback the failure is reported, with NaN for the solution.
    alone = program(qp, "daqp", solver_options={"iter_limit": 1}, fallback=None).solve(
        np.zeros(7) * np.nan
    )
    assert not alone.ok and not alone.fallback and np.all(np.isnan(alone.x))


def test_an_infeasible_qp_fails_after_the_fallback_too():
    qp = ParametricQp(1, 2, 0, "daqp")
    qp.update(np.eye(1), np.zeros(1), np.array([[1.0], [1.0]]), np.array([1.0, -np.inf]),
              np.array([np.inf, 0.0]))  # fmt: skip
    result = qp.solve()
    assert not result.ok and result.fallback
    assert "Infeasible" in result.status
    assert qp.num_fallbacks == 1


def test_a_misspelled_daqp_setting_fails_loudly():
    qp = ParametricQp(1, 1, 0, "daqp", solver_options={"polish": 1})
    qp.update(np.eye(1), np.zeros(1), np.eye(1), -np.ones(1), np.ones(1))
    with pytest.raises(TypeError, match="polish"):
        qp.solve()


def controller_context(solver: str):
    """The standing scenario's controller with `solver`, its inputs fixed at the start pose."""
    import dataclasses

    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario

    scenario = load_scenario(Path(__file__).parents[1] / "diagrams" / "stand.yaml")
    qp = dataclasses.replace(scenario.controller.qp, solver=solver)
    scenario = dataclasses.replace(
        scenario, controller=dataclasses.replace(scenario.controller, qp=qp)
    )
    built = build_diagram(scenario)
    c = built.controller
    ctx = c.CreateDefaultContext()
    c.GetInputPort("robot_state").FixValue(
        ctx, np.concatenate([built.initial_positions, np.zeros(c.robot.nv)])
    )
    return c, ctx


def test_the_controller_ticks_on_clarabel_when_daqp_fails(monkeypatch):
    """The safety path in the loop: DAQP failing every solve leaves the tick solved (by the
    fallback) with Clarabel's torques (to its tolerance), the fallback counted, the torques
    applied."""
    reference_controller, reference_ctx = controller_context("clarabel")
    reference = reference_controller.solve_for(reference_ctx)

    def failing(H, f, A, bupper, blower, sense, **kwargs):
        return np.full(len(f), np.nan), np.nan, -4, {"iterations": 1000, "solve_time": 0.0}

    def failing_compiled(self, H, f, A, lb, ub, sense, d, guess, x):
        x[:] = np.nan
        return -4, 1000, 0.0

    # both ways to DAQP: its C function from compiled code (default settings) and daqp.solve
    monkeypatch.setattr(qp_module.daqp, "solve", failing)
    monkeypatch.setattr(qp_module.compiled.DaqpCall, "solve", failing_compiled)
    controller, ctx = controller_context("daqp")
    sol = controller.solve_for(ctx)
    assert sol.ok and sol.result.fallback
    np.testing.assert_allclose(sol.u, reference.u, atol=1e-6)
    assert sum(qp.num_fallbacks for qp in controller.task.qp._qps.values()) == 1
    update = controller.EvalUniquePeriodicDiscreteUpdate(ctx)
    np.testing.assert_allclose(controller.output_value(update, "actuation"), reference.u, atol=1e-6)


def test_the_kept_arrays_scale_as_equilibrate_does():
    """The in-place scaling DAQP's update uses gives equilibrate's numbers to 1e-12, tick after
    tick on the same arrays."""
    from drake_biped.control.qp import _Equilibrator, equilibrate

    kept = {}
    for qp in SNAPSHOTS:
        A = np.vstack([qp.A, qp.A_eq])
        lb, ub = np.concatenate([qp.lb, qp.b_eq]), np.concatenate([qp.ub, qp.b_eq])
        scale = kept.setdefault(qp.key(), _Equilibrator(len(qp.f), len(lb)))
        want = equilibrate(qp.H, qp.f, A, lb, ub)
        for got, expected in zip(scale(qp.H, qp.f, A, lb, ub), want, strict=True):
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    "solver, config_scale, scaled",
    [("clarabel", None, False), ("clarabel", True, True), ("osqp", None, True)],
)
def test_the_clf_qp_solves_scaled_as_its_config_says(robot, solver, config_scale, scaled):
    """ClfQpConfig.scaled_qp reaches the QP: None is the solver's default (qp.DEFAULT_SCALE:
    Clarabel with its own scaling, the caller's numbers in its program; OSQP scaled), True
    hands Clarabel the scaled QP."""
    from drake_biped.control.clf_qp import ClfQp, ClfQpConfig
    from drake_biped.control.contact_mode import BOTH

    config = ClfQpConfig(solver=solver, scaled_qp=config_scale)
    qp = ClfQp(config, robot.B, {BOTH: 3}, torque_limits=robot.torque_limits())._qps[BOTH]
    n, m = qp.num_vars, qp.num_ineq
    H, f = np.diag(np.geomspace(4e4, 1e-2, n)), np.linspace(-1.0, 1.0, n)
    qp.update(H, f, np.eye(m, n), np.full(m, -1.0), np.full(m, 1.0))
    x = np.linspace(0.1, 0.7, n)
    cost = qp.prog.GetAllCosts()[0].evaluator()
    callers = cost.Eval(x)[0] == pytest.approx(0.5 * x @ H @ x + f @ x, rel=1e-12)
    assert callers == (not scaled)  # scaled, the program's variables are x / d
