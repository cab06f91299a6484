"""The RES-CLF of eqs. (29)-(32)."""

import numpy as np
import pytest

from drake_biped.clf import ResClf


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
