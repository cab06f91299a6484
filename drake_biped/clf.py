"""The rapidly exponentially stabilizing control Lyapunov function (RES-CLF), eqs. (7), (29)-(33).

For k outputs of relative degree two, the output coordinates eta = [y; y_dot] obey the linear
system eta_dot = F eta + G mu of eq. (7), mu = y_ddot. P solves the CARE of eq. (30) with Q and
R = I. The RES-CLF scales it with epsilon (Ames et al. 2014):

    V(eta) = eta' P_eps eta,   P_eps = I_eps P I_eps,   I_eps = diag(epsilon I, I),

and asks V_dot <= -rate V. Here `epsilon` is the chapter's and the source code's (larger is
faster; the source used 50): it is 1/epsilon of Ames et al., whose epsilon in (0, 1] shrinks to
speed convergence. The min-norm controller that meets the condition is a PD law with gains
epsilon^2 and sqrt(3) epsilon for Q = I.

The rate (`RATE_CONVENTIONS`). The chapter writes it three ways and the source a fourth:

- "theory" (default): c3 epsilon with c3 = lambda_min(Q) / lambda_max(P), the RES-CLF of
  eqs. (14), (18), (20) (c3 / epsilon there, epsilon inverted); 18.3 /s at epsilon = 50. It is
  what the PD law above achieves, so the CLF row is feasible whenever the outputs can be driven.
- "eq33": epsilon, eq. (31)/(33) read literally (V_dot <= -epsilon V); 50 /s.
- "source": epsilon / lambda_max(P_eps), the authors' MATLAB (calcEOM_Case8_1_bc.m, case
  'QP-OCLF': gamma = 1 / lambdaPemax, psi0 = LfV + gamma ep V); 0.0116 /s at epsilon = 50,
  1585 times slower than "theory".

The CLF row's multiplier (`max_multiplier`), which an exact penalty on the relaxation must
exceed. With no other row binding and the outputs' accelerations mu free, the QP min |mu|^2 s.t.
L_f V + L_g V mu <= -rate V has, when the row binds, mu = -b L_g V' / |L_g V|^2 with
b = rate V + L_f V, and the row's multiplier lambda = 2 b / |L_g V|^2 (stationarity:
2 mu + lambda L_g V' = 0). It is homogeneous of degree 0 in eta and the outputs decouple, so its
supremum is that of one output over the directions of (y, y_dot): with L_g V = 2 eta' P_eps G
=: n'eta, sup = 2 max {eta' M eta : n'eta = 1}, M = rate P_eps + F'P_eps + P_eps F, a concave
quadratic on that line (M < 0 on n'eta = 0, the CLF property). For "theory" it is exactly
epsilon / 2, reached at y_dot = epsilon y (a growing error); in the QP's row normalized by
1 / lambda_max(P_eps) (clf_qp.py) that is (epsilon / 2) lambda_max(P_eps) ~ (sqrt(3) / 2)
epsilon^3 = 1.08e5 at epsilon = 50.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import ContinuousAlgebraicRiccatiEquation

RATE_CONVENTIONS = ("theory", "eq33", "source")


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


def _max_multiplier(epsilon: float, rate: float) -> float:
    """sup over eta of 2 (rate V + L_f V) / |L_g V|^2 for one output (module docstring)."""
    F, G, P, _ = _care(1)
    scale = np.array([epsilon, 1.0])
    P_eps = P * np.outer(scale, scale)
    M = rate * P_eps + F.T @ P_eps + P_eps @ F
    n = 2.0 * P_eps @ G[:, 0]
    eta0 = n / (n @ n)  # n'eta0 = 1
    w = np.array([-n[1], n[0]])  # the line's direction, n'w = 0
    return 2.0 * float(eta0 @ M @ eta0 - (w @ M @ eta0) ** 2 / (w @ M @ w))


class ResClf:
    """The RES-CLF of `num_outputs` relative-degree-two outputs (eqs. 29-32).

    Args:
        num_outputs: k, the number of outputs y.
        epsilon: the convergence rate parameter (> 0; the chapter's epsilon, 50 in the source).
        rate_convention: how the required decay rate follows from epsilon, one of
            RATE_CONVENTIONS (module docstring).
    """

    def __init__(self, num_outputs: int, epsilon: float, rate_convention: str = "theory"):
        if num_outputs < 1:
            raise ValueError(f"a CLF needs at least one output, got {num_outputs}")
        if not epsilon > 0:
            raise ValueError(f"the CLF epsilon must be positive, got {epsilon}")
        if rate_convention not in RATE_CONVENTIONS:
            raise ValueError(
                f"the CLF rate convention must be one of {', '.join(RATE_CONVENTIONS)}, "
                f"got {rate_convention!r}"
            )
        self.num_outputs = num_outputs
        self.epsilon = epsilon
        self.rate_convention = rate_convention
        F, G, P, c3 = _care(num_outputs)
        k = num_outputs
        scale = np.concatenate([np.full(k, epsilon), np.ones(k)])
        self.F, self.G = F, G
        self.P = P * np.outer(scale, scale)  # I_eps P I_eps
        lambda_max = float(np.max(np.linalg.eigvalsh(self.P)))
        rates = {"theory": c3 * epsilon, "eq33": epsilon, "source": epsilon / lambda_max}
        self.rate = rates[rate_convention]  # V_dot <= -rate V
        self.normalization = 1.0 / lambda_max  # 1 / lambda_max(P_eps)
        self.max_multiplier = _max_multiplier(epsilon, self.rate)
        self._PF = F.T @ self.P + self.P @ F
        self._PG2 = 2.0 * self.P @ G

    def evaluate(self, eta: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(V, L_f V, L_g V) at eta (eqs. 29 and 32): V_dot = L_f V + L_g V mu."""
        return float(eta @ self.P @ eta), float(eta @ self._PF @ eta), eta @ self._PG2

    def pd_gains(self) -> tuple[float, float]:
        """(Kp, Kd) of the law mu = -epsilon G'P I_eps eta = -Kp y - Kd y_dot (per output, Q = I),
        which meets V_dot <= -(c3 epsilon) V: in xi = I_eps eta, xi_dot = epsilon (F - GG'P) xi."""
        k = self.num_outputs
        K = self.epsilon * (self.G.T @ self.P)  # G'P_eps = G'P I_eps (G picks the unscaled rows)
        return float(K[0, 0]), float(K[0, k])
