"""The rapidly exponentially stabilizing CLF (RES-CLF), eqs. (5)-(7), (29)-(33).

Outputs of relative degree two, y2 (eq. 4), and optionally of relative degree one, y1 (eq. 5, the
human-inspired hip velocity of eq. 50), are carried in the output coordinates

    eta = [y1; y2; y2_dot],    eta_dot = F eta + G mu,    mu = [y1_dot; y2_ddot]     (eq. 7)

with F, G of eq. (7) for (4) or (5) (k1 = 0 gives the first). P solves the CARE of eq. (30) with
Q and R = I. The RES-CLF scales it with epsilon (Ames et al. 2014):

    V(eta) = eta' P_eps eta,   P_eps = I_eps P I_eps,   I_eps = diag(I_k1, epsilon I_k2, I_k2),

and asks V_dot <= -rate V (below). In the coordinates
xi = I_eps eta, xi_dot = epsilon (F xi + G mu'), mu' = [mu1 / epsilon; mu2 / epsilon]: time runs
epsilon times faster, which is why y1 (one derivative from mu) is not scaled and y2 (two) is.
Here `epsilon` is the chapter's and the source code's (larger is faster; the source used 50): it
is 1/epsilon of Ames et al., whose epsilon in (0, 1] shrinks to speed convergence. The min-norm
controller that meets the condition is a P law of gain epsilon on y1 and a PD law with gains
epsilon^2 and sqrt(3) epsilon on y2 for Q = I; it meets V_dot <= -(c3 epsilon) V with
c3 = lambda_min(Q) / lambda_max(P).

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
With outputs of relative degree one as well, the supremum is the larger of the two kinds' (the
ratio of sums is at most the largest ratio): one relative-degree-one output has V = y1^2 (P = 1),
L_f V = 0, L_g V = 2 y1, so lambda = 2 rate y1^2 / (4 y1^2) = rate / 2.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import ContinuousAlgebraicRiccatiEquation

RATE_CONVENTIONS = ("theory", "eq33", "source")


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


def _max_multiplier(epsilon: float, rate: float) -> float:
    """sup over eta of 2 (rate V + L_f V) / |L_g V|^2 for one output (module docstring)."""
    F, G, P, _ = _care(0, 1)
    scale = np.array([epsilon, 1.0])
    P_eps = P * np.outer(scale, scale)
    M = rate * P_eps + F.T @ P_eps + P_eps @ F
    n = 2.0 * P_eps @ G[:, 0]
    eta0 = n / (n @ n)  # n'eta0 = 1
    w = np.array([-n[1], n[0]])  # the line's direction, n'w = 0
    return 2.0 * float(eta0 @ M @ eta0 - (w @ M @ eta0) ** 2 / (w @ M @ w))


class ResClf:
    """The RES-CLF of `num_outputs` relative-degree-two outputs and `num_rd1` relative-degree-one
    outputs (eqs. 5-7, 29-32).

    Args:
        num_outputs: k2, the number of relative-degree-two outputs y2.
        epsilon: the convergence rate parameter (> 0; the chapter's epsilon, 50 in the source).
        rate_convention: how the required decay rate follows from epsilon, one of
            RATE_CONVENTIONS (module docstring).
        num_rd1: k1, the number of relative-degree-one outputs y1 (eq. 5), default none.
    """

    def __init__(
        self, num_outputs: int, epsilon: float, rate_convention: str = "theory", num_rd1: int = 0
    ):
        if num_outputs < 0 or num_rd1 < 0 or num_outputs + num_rd1 < 1:
            raise ValueError(
                f"a CLF needs at least one output, got {num_rd1} of relative degree one and "
                f"{num_outputs} of relative degree two"
            )
        if not epsilon > 0:
            raise ValueError(f"the CLF epsilon must be positive, got {epsilon}")
        if rate_convention not in RATE_CONVENTIONS:
            raise ValueError(
                f"the CLF rate convention must be one of {', '.join(RATE_CONVENTIONS)}, "
                f"got {rate_convention!r}"
            )
        self.rate_convention = rate_convention
        self.num_outputs = num_outputs
        self.num_rd1 = num_rd1
        self.epsilon = epsilon
        F, G, P, c3 = _care(num_rd1, num_outputs)
        k1, k2 = num_rd1, num_outputs
        scale = np.concatenate([np.ones(k1), np.full(k2, epsilon), np.ones(k2)])
        self.F, self.G = F, G
        self.P = P * np.outer(scale, scale)  # I_eps P I_eps
        lambda_max = float(np.max(np.linalg.eigvalsh(self.P)))
        rates = {"theory": c3 * epsilon, "eq33": epsilon, "source": epsilon / lambda_max}
        self.rate = rates[rate_convention]  # V_dot <= -rate V
        self.normalization = 1.0 / lambda_max  # 1 / lambda_max(P_eps)
        multipliers = [_max_multiplier(epsilon, self.rate)] if k2 else []
        self.max_multiplier = max(multipliers + ([0.5 * self.rate] if k1 else []))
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
