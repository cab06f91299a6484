"""The RES-CLF of eqs. (29)-(32)."""

import numpy as np
import pytest

from drake_biped.control.clf import ResClf

EPS = 50.0


def test_unscaled_P_solves_the_care():
    clf = ResClf(2, 1.0)
    F, G, P = clf.F, clf.G, clf.P
    residual = F.T @ P + P @ F - P @ G @ G.T @ P + np.eye(4)
    np.testing.assert_allclose(residual, 0.0, atol=1e-9)
    # Q = I, one double integrator: P = [[sqrt 3, 1], [1, sqrt 3]] per output.
    assert P[0, 0] == pytest.approx(np.sqrt(3.0))
    assert P[0, 2] == pytest.approx(1.0)


@pytest.mark.parametrize("epsilon", [5.0, 50.0])
def test_pd_law_meets_the_res_clf_condition(epsilon):
    clf = ResClf(3, epsilon)
    kp, kd = clf.pd_gains()
    assert kp == pytest.approx(epsilon**2)
    assert kd == pytest.approx(np.sqrt(3.0) * epsilon)
    rng = np.random.default_rng(0)
    for _ in range(100):
        eta = rng.normal(size=6)
        V, LfV, LgV = clf.evaluate(eta)
        mu = -kp * eta[:3] - kd * eta[3:]
        assert LfV + LgV @ mu <= -clf.rate * V + 1e-9
    # ... and doing nothing does not (somewhere).
    eta = np.array([0, 0, 0, 1.0, 0, 0])
    V, LfV, LgV = clf.evaluate(eta)
    assert LfV > -clf.rate * V


def test_bad_arguments():
    with pytest.raises(ValueError, match="epsilon must be positive"):
        ResClf(2, 0.0)
    with pytest.raises(ValueError, match="at least one output"):
        ResClf(0, 1.0)


def test_mixed_relative_degree_one_plus_one_care_by_hand():
    """eta = [y1; y2; y2_dot] (eq. 7 for eq. 5): F = [[0,0,0],[0,0,1],[0,0,0]],
    G = [[1,0],[0,0],[0,1]]. With Q = I, R = I the CARE F'P + PF - PGG'P + I = 0 decouples:
    for y1, -p^2 + 1 = 0, p = 1; for (y2, y2_dot), the double integrator's
    [[sqrt 3, 1], [1, sqrt 3]]. So P = blkdiag(1, [[sqrt 3, 1], [1, sqrt 3]]), and
    c3 = 1 / lambda_max(P) = 1 / (sqrt 3 + 1)."""
    clf = ResClf(1, 1.0, num_rd1=1)
    np.testing.assert_array_equal(clf.F, [[0, 0, 0], [0, 0, 1], [0, 0, 0]])
    np.testing.assert_array_equal(clf.G, [[1, 0], [0, 0], [0, 1]])
    r3 = np.sqrt(3.0)
    np.testing.assert_allclose(clf.P, [[1, 0, 0], [0, r3, 1], [0, 1, r3]], atol=1e-9)
    assert clf.rate == pytest.approx(1.0 / (r3 + 1.0))
    assert clf.num_coordinates == 3


@pytest.mark.parametrize("epsilon", [5.0, 50.0])
def test_mixed_relative_degree_scaling_and_law(epsilon):
    """I_eps = diag(1, epsilon, 1): y1 unscaled. The law mu = -K eta (P on y1 with gain
    epsilon, PD on y2) meets V_dot <= -rate V, and the row's multiplier bound holds."""
    clf = ResClf(2, epsilon, num_rd1=1)
    r3 = np.sqrt(3.0)
    assert clf.P[0, 0] == pytest.approx(1.0)  # y1: not scaled
    assert clf.P[1, 1] == pytest.approx(r3 * epsilon**2)  # y2: scaled by epsilon twice
    assert clf.P[1, 3] == pytest.approx(epsilon)
    K = clf.gains()
    assert K[0, 0] == pytest.approx(epsilon)  # mu1 = -epsilon y1
    assert clf.pd_gains() == pytest.approx((epsilon**2, r3 * epsilon))
    rng = np.random.default_rng(1)
    for _ in range(200):
        eta = rng.normal(size=clf.num_coordinates)
        V, LfV, LgV = clf.evaluate(eta)
        assert LfV + LgV @ (-K @ eta) <= -clf.rate * V + 1e-9
        # The multiplier of the CLF row for free mu, 2 (rate V + LfV) / |LgV|^2, stays below
        # max_multiplier (the exact penalty's bound).
        assert 2 * (clf.rate * V + LfV) / (LgV @ LgV) <= clf.max_multiplier * (1 + 1e-9)
    assert clf.max_multiplier == pytest.approx(max(epsilon / 2, clf.rate / 2), rel=1e-6)


@pytest.mark.parametrize("epsilon", [5.0, 50.0])
def test_lie_derivatives_are_the_time_derivative_of_V(epsilon):
    """L_f V + L_g V mu = d/dt (eta' P_eps eta) along eta_dot = F eta + G mu (eq. 7), for random
    eta and mu (finite differences of V, independent of how evaluate() builds its matrices)."""
    clf = ResClf(3, epsilon)
    rng = np.random.default_rng(4)
    h = 1e-7
    for _ in range(20):
        eta, mu = rng.normal(size=6), rng.normal(size=3)
        V, LfV, LgV = clf.evaluate(eta)
        eta_dot = clf.F @ eta + clf.G @ mu
        V_plus = clf.evaluate(eta + h * eta_dot)[0]
        V_minus = clf.evaluate(eta - h * eta_dot)[0]
        assert LfV + LgV @ mu == pytest.approx((V_plus - V_minus) / (2 * h), rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("rate", ["theory", "eq33", "source"])
def test_max_multiplier_is_the_supremum_over_eta(rate):
    """2 (rate V + L_f V) / |L_g V|^2 over many directions never exceeds max_multiplier and comes
    within 0.1 % of it; for "theory" it is epsilon / 2, reached at y_dot = epsilon y."""
    clf = ResClf(1, EPS, rate)
    angles = np.linspace(0.0, np.pi, 20001)
    ratios = []
    for a in angles:
        eta = np.array([np.cos(a), np.sin(a)])
        V, LfV, LgV = clf.evaluate(eta)
        if abs(LgV[0]) > 1e-9:
            ratios.append(2 * (clf.rate * V + LfV) / LgV[0] ** 2)
    assert max(ratios) <= clf.max_multiplier * (1 + 1e-9)
    assert max(ratios) >= clf.max_multiplier * (1 - 1e-3)
    if rate == "theory":
        assert clf.max_multiplier == pytest.approx(EPS / 2, rel=1e-9)
        V, LfV, LgV = clf.evaluate(np.array([1.0, EPS]))
        assert 2 * (clf.rate * V + LfV) / LgV[0] ** 2 == pytest.approx(EPS / 2, rel=1e-9)


def test_rate_conventions():
    theory, eq33, source = (ResClf(2, EPS, r) for r in ("theory", "eq33", "source"))
    assert theory.rate == pytest.approx(EPS / (1 + np.sqrt(3)))  # c3 = 1 / lambda_max(P)
    assert theory.rate == pytest.approx(18.30, abs=0.01)
    assert eq33.rate == EPS
    assert source.rate == pytest.approx(EPS / np.max(np.linalg.eigvalsh(source.P)))
    assert source.rate == pytest.approx(0.01155, abs=1e-5)
    assert 1.0 / theory.normalization == pytest.approx(4330.7, abs=0.1)
    with pytest.raises(ValueError, match="rate convention"):
        ResClf(2, EPS, "fast")
