"""Exact gradients for the gait optimization: the same numpy code runs on floats or on
AutoDiffXd object arrays (pydrake), and a linear solve that propagates derivatives."""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff


def is_autodiff(x) -> bool:
    return np.asarray(x).dtype == object


def value_of(x) -> np.ndarray:
    """The float values of a float or AutoDiffXd array (or scalar)."""
    x = np.asarray(x)
    return ExtractValue(x.ravel()).reshape(x.shape) if x.dtype == object else x.astype(float)


def solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x = A^-1 b for float or AutoDiffXd A, b (b a vector). With derivatives: one float
    factorization, x' = A^-1 (b' - A' x), the residual b - A x0 carrying b' - A' x0."""
    if not (is_autodiff(A) or is_autodiff(b)):
        return np.linalg.solve(A, b)
    A0 = value_of(A)
    x0 = np.linalg.solve(A0, value_of(b))
    residual = np.asarray(b - A @ x0)
    dx = np.linalg.solve(A0, ExtractGradient(residual))
    return InitializeAutoDiff(x0, dx).ravel()


def with_gradients(f):
    """Wraps f(z) (float or AutoDiffXd z) for a MathematicalProgram: an AutoDiffXd z is seeded
    with the identity (one derivative per variable), so f's gradient is exact."""

    def wrapped(z):
        if z.dtype != object:
            return f(z)
        value = ExtractValue(z).ravel()
        raw = f(InitializeAutoDiff(value).ravel())
        out = np.atleast_1d(np.asarray(raw, dtype=object))
        grad = ExtractGradient(out)
        if grad.shape[1] != value.size:  # rows that do not depend on z
            grad = np.zeros((out.size, value.size))
        result = InitializeAutoDiff(value_of(out), grad @ ExtractGradient(z)).ravel()
        return result[0] if np.ndim(raw) == 0 else result

    return wrapped
