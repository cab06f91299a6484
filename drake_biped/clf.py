"""The rapidly exponentially stabilizing control Lyapunov function (RES-CLF), eqs. (7), (29)-(33).

For k outputs of relative degree two, the output coordinates eta = [y; y_dot] obey the linear
system eta_dot = F eta + G mu of eq. (7), mu = y_ddot. P solves the CARE of eq. (30) with Q and
R = I. The RES-CLF scales it with epsilon (Ames et al. 2014):

    V(eta) = eta' P_eps eta,   P_eps = I_eps P I_eps,   I_eps = diag(epsilon I, I),

and asks V_dot <= -(c3 epsilon) V with c3 = lambda_min(Q) / lambda_max(P). Here `epsilon` is the
chapter's and the source code's (larger is faster; the source used 50): it is 1/epsilon of Ames
et al., whose epsilon in (0, 1] shrinks to speed convergence. The min-norm controller that
meets the condition is a PD law with gains epsilon^2 and sqrt(3) epsilon for Q = I.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import ContinuousAlgebraicRiccatiEquation


@functools.lru_cache(maxsize=32)
def _care(num_outputs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    k = num_outputs
    F = np.zeros((2 * k, 2 * k))
    F[:k, k:] = np.eye(k)
    G = np.vstack([np.zeros((k, k)), np.eye(k)])
    Q = np.eye(2 * k)
    P = ContinuousAlgebraicRiccatiEquation(F, G, Q, np.eye(k))
    c3 = float(np.min(np.linalg.eigvalsh(Q)) / np.max(np.linalg.eigvalsh(P)))
    return F, G, P, c3


class ResClf:
    """The RES-CLF of `num_outputs` relative-degree-two outputs (eqs. 29-32).

    Args:
        num_outputs: k, the number of outputs y.
        epsilon: the convergence rate parameter (> 0; the chapter's epsilon, 50 in the source).
    """

    def __init__(self, num_outputs: int, epsilon: float):
        if num_outputs < 1:
            raise ValueError(f"a CLF needs at least one output, got {num_outputs}")
        if not epsilon > 0:
            raise ValueError(f"the CLF epsilon must be positive, got {epsilon}")
        self.num_outputs = num_outputs
        self.epsilon = epsilon
        F, G, P, c3 = _care(num_outputs)
        k = num_outputs
        scale = np.concatenate([np.full(k, epsilon), np.ones(k)])
        self.F, self.G = F, G
        self.P = P * np.outer(scale, scale)  # I_eps P I_eps
        self.rate = c3 * epsilon  # V_dot <= -rate V
        self.normalization = 1.0 / float(np.max(np.linalg.eigvalsh(self.P)))  # 1 / lambda_max
        self._PF = F.T @ self.P + self.P @ F
        self._PG2 = 2.0 * self.P @ G

    def evaluate(self, eta: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(V, L_f V, L_g V) at eta (eqs. 29 and 32): V_dot = L_f V + L_g V mu."""
        return float(eta @ self.P @ eta), float(eta @ self._PF @ eta), eta @ self._PG2

    def pd_gains(self) -> tuple[float, float]:
        """(Kp, Kd) of the law mu = -epsilon G'P I_eps eta = -Kp y - Kd y_dot (per output, Q = I),
        which meets V_dot <= -rate V: in xi = I_eps eta, xi_dot = epsilon (F - GG'P) xi."""
        k = self.num_outputs
        K = self.epsilon * (self.G.T @ self.P)  # G'P_eps = G'P I_eps (G picks the unscaled rows)
        return float(K[0, 0]), float(K[0, k])
