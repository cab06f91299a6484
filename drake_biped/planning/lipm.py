"""The linear inverted pendulum model (LIPM) of the chapter, eqs. 25-27.

State x = [x_c, xdot_c, x_z] (COM x [m], COM x velocity [m/s], ZMP x [m]), input u = xdot_z
[m/s], the ZMP's rate, held constant over each sample (zero-order hold).

Two discretizations are offered. "euler" is eq. 26 literally (forward Euler). "exact" (the
default) is the zero-order-hold solution of the continuous model, the matrix exponential, in
closed form: with omega^2 = g / z0 ~ 12 1/s^2 and dT = 0.1 s, omega dT ~ 0.35, and Euler's one-step
growth of the unstable mode is already ~5 % short (1 + 0.35 = 1.35 against e^0.35 = 1.42),
compounding over a 30-step horizon (Euler's xi_N grows e^9.0 instead of e^10.5); the full robot
follows physics, not Euler, so its plan should too.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

DISCRETIZATIONS: tuple[str, ...] = ("exact", "euler")


def lipm_omega(com_height: float, g: float = 9.81) -> float:
    """omega = sqrt(g / z0) [1/s] of eq. 25; raises ValueError unless both are positive."""
    if not (com_height > 0.0 and math.isfinite(com_height)):
        raise ValueError(f"the COM height z0 must be positive [m], got {com_height}")
    if not (g > 0.0 and math.isfinite(g)):
        raise ValueError(f"gravity g must be positive [m/s^2], got {g}")
    return math.sqrt(g / com_height)


def lipm_state_at(x: np.ndarray, u: float, tau, omega: float) -> np.ndarray:
    """The exact LIPM state a time tau [s] after state x with the input u held constant.

    The continuous solution of eq. 25 for interpolating between MPC samples: with
    x_z = x_z0 + u tau, the offset e = x_c - x_z obeys eddot = omega^2 e. Returns shape (3,) for
    a scalar tau, else (len(tau), 3).
    """
    xc, vc, xz = x[0], x[1], x[2]
    one = isinstance(tau, float)
    if one:  # one instant (the planner's outputs, every control tick): Python floats, whose
        # operations are numpy's to the bit; numpy's cosh and sinh (math's differ in the last bit)
        ch, sh = float(np.cosh(omega * tau)), float(np.sinh(omega * tau))
    else:
        tau = np.asarray(tau, dtype=float)
        ch, sh = np.cosh(omega * tau), np.sinh(omega * tau)
    e0, de0 = xc - xz, vc - u
    zmp = xz + u * tau
    com = zmp + e0 * ch + de0 * sh / omega
    vel = u + e0 * omega * sh + de0 * ch
    return np.array([com, vel, zmp]) if one else np.stack([com, vel, zmp], axis=-1)


def discrete_lipm(
    omega: float, dt: float, discretization: str = "exact"
) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of x_{t+1} = A_d x_t + B_d u_t over a sample dt [s].

    "euler" is eq. 26; "exact" is the zero-order hold, expm([[A, B], [0, 0]] dt), in closed form.
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"the sampling time dt must be positive [s], got {dt}")
    if discretization == "euler":
        w2dt = omega * omega * dt
        A = np.array([[1.0, dt, 0.0], [w2dt, 1.0, -w2dt], [0.0, 0.0, 1.0]])
        B = np.array([0.0, 0.0, dt])
    elif discretization == "exact":
        ch, sh = math.cosh(omega * dt), math.sinh(omega * dt)
        A = np.array([[ch, sh / omega, 1.0 - ch], [omega * sh, ch, -omega * sh], [0.0, 0.0, 1.0]])
        B = np.array([dt - sh / omega, 1.0 - ch, dt])
    else:
        raise ValueError(
            f"unknown discretization {discretization!r}: choose one of {', '.join(DISCRETIZATIONS)}"
        )
    return A, B


@dataclasses.dataclass(frozen=True)
class LipmPrediction:
    """The condensed N-step prediction of eq. 27, X = A_bar x0 + B_bar U.

    X stacks x_1 .. x_N (3N rows, state-major: rows 3k, 3k+1, 3k+2 are x_c, xdot_c, x_z of
    x_{k+1}); U = [u_0 .. u_{N-1}]. The per-component blocks (N rows each) are views into it.
    """

    A_bar: np.ndarray  # (3N, 3)
    B_bar: np.ndarray  # (3N, N)
    A_d: np.ndarray  # (3, 3) one-step matrices
    B_d: np.ndarray  # (3,)
    omega: float  # [1/s]
    dt: float  # [s]
    discretization: str

    @property
    def num_steps(self) -> int:
        return self.B_bar.shape[1]

    def rows(self, component: int) -> tuple[np.ndarray, np.ndarray]:
        """(A, B), (N, 3) and (N, N), mapping x0, U to component 0 (x_c), 1 (xdot_c) or 2 (x_z)."""
        return self.A_bar[component::3], self.B_bar[component::3]

    def predict(self, x0: np.ndarray, U: np.ndarray) -> np.ndarray:
        """The states x_0 .. x_N, shape (N+1, 3), x_0 included."""
        X = (self.A_bar @ x0 + self.B_bar @ U).reshape(-1, 3)
        return np.vstack([np.asarray(x0, dtype=float)[None, :], X])


def lipm_prediction(
    omega: float, dt: float, num_steps: int, discretization: str = "exact"
) -> LipmPrediction:
    """The condensed prediction matrices A_bar, B_bar of eq. 27 for N = num_steps samples."""
    if num_steps < 1:
        raise ValueError(f"the horizon needs at least one step, got num_steps={num_steps}")
    A, B = discrete_lipm(omega, dt, discretization)
    n = num_steps
    A_bar = np.zeros((3 * n, 3))
    B_bar = np.zeros((3 * n, n))
    power = np.eye(3)
    powers_B = []  # A^j B for j = 0 .. N-1
    for j in range(n):
        powers_B.append(power @ B)
        power = A @ power
        A_bar[3 * j : 3 * j + 3] = power
    for k in range(n):  # x_{k+1} = A^{k+1} x0 + sum_{j<=k} A^{k-j} B u_j
        for j in range(k + 1):
            B_bar[3 * k : 3 * k + 3, j] = powers_B[k - j]
    return LipmPrediction(A_bar, B_bar, A, B, omega, dt, discretization)
