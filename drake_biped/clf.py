"""The rapidly exponentially stabilizing control Lyapunov function (RES-CLF), eqs. (5)-(7), (29)-(33).

Outputs of relative degree two, y2 (eq. 4), and optionally of relative degree one, y1 (eq. 5, the
human-inspired hip velocity of eq. 50), are carried in the output coordinates

    eta = [y1; y2; y2_dot],    eta_dot = F eta + G mu,    mu = [y1_dot; y2_ddot]     (eq. 7)

with F, G of eq. (7) for (4) or (5) (k1 = 0 gives the first). P solves the CARE of eq. (30) with
Q and R = I. The RES-CLF scales it with epsilon (Ames et al. 2014):

    V(eta) = eta' P_eps eta,   P_eps = I_eps P I_eps,   I_eps = diag(I_k1, epsilon I_k2, I_k2),

and asks V_dot <= -(c3 epsilon) V with c3 = lambda_min(Q) / lambda_max(P). In the coordinates
xi = I_eps eta, xi_dot = epsilon (F xi + G mu'), mu' = [mu1 / epsilon; mu2 / epsilon]: time runs
epsilon times faster, which is why y1 (one derivative from mu) is not scaled and y2 (two) is.
Here `epsilon` is the chapter's and the source code's (larger is faster; the source used 50): it
is 1/epsilon of Ames et al., whose epsilon in (0, 1] shrinks to speed convergence. The min-norm
controller that meets the condition is a P law of gain epsilon on y1 and a PD law with gains
epsilon^2 and sqrt(3) epsilon on y2 for Q = I.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import ContinuousAlgebraicRiccatiEquation


def linear_output_dynamics(num_rd1: int, num_rd2: int) -> tuple[np.ndarray, np.ndarray]:
    """(F, G) of eq. (7) for k1 relative-degree-one and k2 relative-degree-two outputs,
    eta = [y1; y2; y2_dot], mu = [y1_dot; y2_ddot]."""
    k1, k2 = num_rd1, num_rd2
    n = k1 + 2 * k2
    F = np.zeros((n, n))
    F[k1 : k1 + k2, k1 + k2 :] = np.eye(k2)
    G = np.zeros((n, k1 + k2))
    G[:k1, :k1] = np.eye(k1)
    G[k1 + k2 :, k1:] = np.eye(k2)
    return F, G


@functools.lru_cache(maxsize=32)
def _care(num_rd1: int, num_rd2: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    F, G = linear_output_dynamics(num_rd1, num_rd2)
    Q = np.eye(len(F))
    P = ContinuousAlgebraicRiccatiEquation(F, G, Q, np.eye(G.shape[1]))
    c3 = float(np.min(np.linalg.eigvalsh(Q)) / np.max(np.linalg.eigvalsh(P)))
    return F, G, P, c3


class ResClf:
    """The RES-CLF of `num_outputs` relative-degree-two outputs and `num_rd1` relative-degree-one
    outputs (eqs. 5-7, 29-32).

    Args:
        num_outputs: k2, the number of relative-degree-two outputs y2.
        epsilon: the convergence rate parameter (> 0; the chapter's epsilon, 50 in the source).
        num_rd1: k1, the number of relative-degree-one outputs y1 (eq. 5), default none.
    """

    def __init__(self, num_outputs: int, epsilon: float, num_rd1: int = 0):
        if num_outputs < 0 or num_rd1 < 0 or num_outputs + num_rd1 < 1:
            raise ValueError(
                f"a CLF needs at least one output, got {num_rd1} of relative degree one and "
                f"{num_outputs} of relative degree two"
            )
        if not epsilon > 0:
            raise ValueError(f"the CLF epsilon must be positive, got {epsilon}")
        self.num_outputs = num_outputs
        self.num_rd1 = num_rd1
        self.epsilon = epsilon
        F, G, P, c3 = _care(num_rd1, num_outputs)
        k1, k2 = num_rd1, num_outputs
        scale = np.concatenate([np.ones(k1), np.full(k2, epsilon), np.ones(k2)])
        self.F, self.G = F, G
        self.P = P * np.outer(scale, scale)  # I_eps P I_eps
        self.rate = c3 * epsilon  # V_dot <= -rate V
        self.normalization = 1.0 / float(np.max(np.linalg.eigvalsh(self.P)))  # 1 / lambda_max
        self._PF = F.T @ self.P + self.P @ F
        self._PG2 = 2.0 * self.P @ G

    @property
    def num_coordinates(self) -> int:
        """The length of eta, k1 + 2 k2."""
        return self.num_rd1 + 2 * self.num_outputs

    def evaluate(self, eta: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(V, L_f V, L_g V) at eta (eqs. 29 and 32): V_dot = L_f V + L_g V mu."""
        return float(eta @ self.P @ eta), float(eta @ self._PF @ eta), eta @ self._PG2

    def gains(self) -> np.ndarray:
        """K of the law mu = -K eta = -epsilon G'P I_eps eta, which meets V_dot <= -rate V:
        in xi = I_eps eta, xi_dot = epsilon (F - GG'P) xi."""
        return self.epsilon * (self.G.T @ self.P)  # G'P_eps = G'P I_eps (G picks unscaled rows)

    def pd_gains(self) -> tuple[float, float]:
        """(Kp, Kd) of the law on one relative-degree-two output, mu = -Kp y - Kd y_dot (Q = I)."""
        if self.num_outputs < 1:
            raise ValueError("pd_gains: this CLF has no relative-degree-two output")
        k1, k2 = self.num_rd1, self.num_outputs
        K = self.gains()
        return float(K[k1, k1]), float(K[k1, k1 + k2])
