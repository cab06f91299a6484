"""The LIPM: eq. 25-27, exact and Euler discretizations, condensed prediction."""

import numpy as np
import pytest
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.primitives import LinearSystem

from drake_biped.planning.lipm import (
    discrete_lipm,
    lipm_omega,
    lipm_prediction,
    lipm_state_at,
)

OMEGA = lipm_omega(0.8)  # sqrt(9.81 / 0.8) ~ 3.50 1/s
DT = 0.1


def test_omega_and_validation():
    assert OMEGA**2 == pytest.approx(9.81 / 0.8)
    with pytest.raises(ValueError, match="COM height"):
        lipm_omega(0.0)
    with pytest.raises(ValueError, match="discretization"):
        discrete_lipm(OMEGA, DT, "rk4")
    with pytest.raises(ValueError, match="dt"):
        discrete_lipm(OMEGA, 0.0)


def test_euler_is_eq_26_literally():
    A, B = discrete_lipm(OMEGA, DT, "euler")
    w2 = OMEGA**2
    np.testing.assert_array_equal(A, [[1.0, DT, 0.0], [w2 * DT, 1.0, -w2 * DT], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(B, [0.0, 0.0, DT])


def test_exact_matches_drakes_zero_order_hold():
    # Eq. 25 in continuous time, xddot_c = omega^2 (x_c - x_z), xdot_z = u: Drake discretizes it.
    w2 = OMEGA**2
    A_c = np.array([[0.0, 1.0, 0.0], [w2, 0.0, -w2], [0.0, 0.0, 0.0]])
    B_c = np.array([0.0, 0.0, 1.0])
    system = LinearSystem(A_c, B_c[:, None], np.eye(3), np.zeros((3, 1)))
    drake = DiscreteTimeApproximation(system, DT)
    A, B = discrete_lipm(OMEGA, DT, "exact")
    np.testing.assert_allclose(A, drake.A(), atol=1e-12)
    np.testing.assert_allclose(B, drake.B()[:, 0], atol=1e-12)


def test_state_at_solves_eq_25():
    x0, u = np.array([0.02, -0.1, 0.05]), 0.3
    taus = np.linspace(0.0, 0.3, 301)
    X = lipm_state_at(x0, u, taus, OMEGA)
    np.testing.assert_allclose(X[0], x0)
    h = taus[1] - taus[0]
    xddot = (X[2:, 0] - 2 * X[1:-1, 0] + X[:-2, 0]) / h**2
    np.testing.assert_allclose(xddot, OMEGA**2 * (X[1:-1, 0] - X[1:-1, 2]), atol=1e-5)
    np.testing.assert_allclose(np.gradient(X[:, 0], h)[1:-1], X[1:-1, 1], atol=1e-4)
    np.testing.assert_allclose(X[:, 2], x0[2] + u * taus)
    A, B = discrete_lipm(OMEGA, DT, "exact")
    np.testing.assert_allclose(lipm_state_at(x0, u, DT, OMEGA), A @ x0 + B * u, atol=1e-14)


def test_one_instant_in_python_floats_is_the_array_path_to_the_bit():
    """A float tau (the planner's outputs every tick) takes the Python-float path: the same
    bits as a 0-d array's, for samples held as arrays (np.float64) or as Python floats."""
    rng = np.random.default_rng(7)
    for _ in range(2000):
        x = rng.uniform(-0.3, 0.3, 3)
        u, tau = rng.uniform(-1.0, 1.0), rng.uniform(0.0, DT)
        expected = lipm_state_at(x, u, np.asarray(tau), OMEGA)
        for sample in (x, x.tolist()):
            now = lipm_state_at(sample, u, tau, OMEGA)
            assert now.shape == (3,) and now.dtype == np.float64
            np.testing.assert_array_equal(now, expected)


@pytest.mark.parametrize("discretization", ["exact", "euler"])
def test_prediction_matches_step_by_step_rollout(discretization):
    n = 30
    pred = lipm_prediction(OMEGA, DT, n, discretization)
    assert pred.A_bar.shape == (3 * n, 3) and pred.B_bar.shape == (3 * n, n)
    rng = np.random.default_rng(0)
    x0, U = rng.normal(size=3) * 0.05, rng.normal(size=n) * 0.2
    A, B = discrete_lipm(OMEGA, DT, discretization)
    x, rollout = x0.copy(), [x0.copy()]
    for u in U:
        x = A @ x + B * u
        rollout.append(x)
    np.testing.assert_allclose(pred.predict(x0, U), np.array(rollout), rtol=1e-10, atol=1e-10)
    A_z, B_z = pred.rows(2)
    np.testing.assert_allclose(A_z @ x0 + B_z @ U, np.array(rollout)[1:, 2], atol=1e-12)


def test_euler_is_visibly_off_against_the_exact_model():
    n = 30
    x0, U = np.array([0.01, 0.0, 0.0]), np.zeros(n)  # 1 cm off balance, ZMP held
    exact = lipm_prediction(OMEGA, DT, n, "exact").predict(x0, U)
    euler = lipm_prediction(OMEGA, DT, n, "euler").predict(x0, U)
    truth = lipm_state_at(x0, 0.0, DT * np.arange(n + 1), OMEGA)
    np.testing.assert_allclose(exact, truth, rtol=1e-9)
    # After one sample the COM has moved cosh(omega dT) - 1 = 6.2 % of its offset; Euler's has
    # not moved at all (its position update uses the old velocity, 0) ...
    assert (truth[1, 0] - x0[0]) / x0[0] == pytest.approx(np.cosh(OMEGA * DT) - 1.0)
    assert euler[1, 0] == x0[0]
    # ... and over 3 s Euler's unstable mode grows (1 + omega dT)^30 = e^9.0, not e^10.5.
    ratio = ((np.exp(OMEGA * DT)) / (1.0 + OMEGA * DT)) ** n
    assert truth[-1, 0] / euler[-1, 0] == pytest.approx(ratio, rel=0.01)
    assert ratio > 4.0
