"""The canonical walking function (CWF) of eq. (49), with its derivatives.

Sign convention (stated once, used everywhere): we write eq. (49) as the chapter does,

    y(t) = exp(alpha4 t) (alpha1 cos(alpha2 t) + alpha3 sin(alpha2 t)) + alpha5,

so a decaying oscillation has alpha4 < 0. Ames et al. write exp(-alpha4 t): their alpha4 is the
negative of ours. The argument t is the phase tau [s] of outputs.py (time along the step on the
ideal gait). A parameter vector is (alpha1, ..., alpha5); a set of outputs stacks them as rows
of an (n, 5) array.
"""

from __future__ import annotations

import numpy as np

NUM_PARAMS = 5


def _parts(alpha: np.ndarray, t):
    alpha = np.asarray(alpha)
    alpha = alpha if alpha.dtype == object else alpha.astype(float)  # AutoDiffXd stays
    a1, a2, a3, a4, a5 = (alpha[..., i] for i in range(NUM_PARAMS))
    e = np.exp(a4 * t)
    c, s = np.cos(a2 * t), np.sin(a2 * t)
    return a1, a2, a3, a4, a5, e, c, s


def cwf(alpha: np.ndarray, t) -> np.ndarray:
    """y(t) of eq. (49); alpha is (5,) or (n, 5) (then t broadcasts against the n rows)."""
    a1, _, a3, _, a5, e, c, s = _parts(alpha, t)
    return e * (a1 * c + a3 * s) + a5


def cwf_dot(alpha: np.ndarray, t) -> np.ndarray:
    """dy/dt of eq. (49)."""
    a1, a2, a3, a4, _, e, c, s = _parts(alpha, t)
    # d/dt [e (a1 c + a3 s)] = e [(a4 a1 + a2 a3) c + (a4 a3 - a2 a1) s]
    return e * ((a4 * a1 + a2 * a3) * c + (a4 * a3 - a2 * a1) * s)


def cwf_ddot(alpha: np.ndarray, t) -> np.ndarray:
    """d^2y/dt^2 of eq. (49)."""
    a1, a2, a3, a4, _, e, c, s = _parts(alpha, t)
    b1, b3 = a4 * a1 + a2 * a3, a4 * a3 - a2 * a1  # cwf_dot = e (b1 c + b3 s)
    return e * ((a4 * b1 + a2 * b3) * c + (a4 * b3 - a2 * b1) * s)


class CwfWithDerivatives:
    """(y, dy/dt, d^2y/dt^2) of eq. (49) for fixed float parameters alpha (n, 5) at one float t,
    as the rows of a (3, n) array: the same numbers as cwf, cwf_dot and cwf_ddot (the same
    operations), with the coefficients that do not depend on t computed once (the controller's
    tick evaluates it every millisecond)."""

    def __init__(self, alpha: np.ndarray):
        a1, a2, a3, a4, a5 = np.array(alpha, dtype=float).T
        b1, b3 = a4 * a1 + a2 * a3, a4 * a3 - a2 * a1  # cwf_dot = e (b1 c + b3 s)
        self._a2, self._a4 = a2, a4
        self._cos = np.array([a1, b1, a4 * b1 + a2 * b3])  # each row's coefficient of e c
        self._sin = np.array([a3, b3, a4 * b3 - a2 * b1])  # and of e s
        self._offset = np.zeros_like(self._cos)
        self._offset[0] = a5
        # (9, n): the rows the compiled tick reads (human_inspired/compiled.phase_outputs)
        self.coefficients = np.vstack([self._cos, self._sin, a2, a4, a5])

    def __call__(self, t: float) -> np.ndarray:
        w = self._a2 * t
        values = self._cos * np.cos(w) + self._sin * np.sin(w)
        values *= np.exp(self._a4 * t)
        values += self._offset
        return values


def cwf_param_jacobian(alpha: np.ndarray, t: np.ndarray) -> np.ndarray:
    """d y(t_k) / d alpha for one output: (len(t), 5), for least-squares fitting."""
    t = np.asarray(t, dtype=float)
    a1, a2, a3, a4, _, e, c, s = _parts(alpha, t)
    inner = a1 * c + a3 * s
    return np.stack(
        [
            e * c,
            e * t * (a3 * c - a1 * s),
            e * s,
            t * e * inner,
            np.ones_like(t),
        ],
        axis=-1,
    )
