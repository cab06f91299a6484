"""The RES-CLF QP with ZMP, torque, contact and normal-force constraints (eqs. 21-24, 31-35).

Decision variables, per contact mode (the soles in contact):

    z = [u_bar; delta],   u_bar = [u; F_1; ...],   F_i = [Fx, Fz, My] of sole i (world, at the
                                                    sole point below the ankle)

With the extended dynamics D v_dot + H = B u + sum J_i' F_i (the line after eq. 24), the
accelerations are affine in u_bar: v_dot = M^-1 [B J'] u_bar - M^-1 H. Keeping the contact
wrenches as variables with the equality "supporting soles do not accelerate" (J v_dot + Jdot_v =
-k_d J v) is the same as eliminating them with eq. (34), and leaves F in reach of the friction,
normal-force and ZMP rows. The outputs then read y_ddot = L_f + A u_bar (eq. 4, errors against the
desired trajectory) and the QP is

    min  |A u_bar + L_f|^2 + p delta^2 + p_1 delta + r_u |u|^2 + r_F |F|^2   (eq. 35, see below)
    s.t. L_f V + L_g V (L_f + A u_bar) <= -rate V + delta,  delta >= 0  (eq. 33, clf.py)
         |u| <= u_max
         F_z >= F_min,  |F_x| <= mu F_z                           (normal force, friction)
         x_z^- <= -M_y / F_z <= x_z^+ for each sole                  (eq. 21, linear in F)
         J_i v_dot + Jdot_v_i = -k_d J_i v                           (contact, eq. 34)

The small regularization picks the internal forces between two feet in double support (they
do not move the robot, so eq. 35 alone leaves them free) and keeps the QP strictly convex.
"""


import dataclasses

import numpy as np

from drake_biped.clf import ResClf
from drake_biped.outputs import OutputStack
from drake_biped.qp import ParametricQp, QpResult
from drake_biped.robot_model import RobotSnapshot

WRENCH_SIZE = 3  # (Fx, Fz, My) in the plane


@dataclasses.dataclass
class ClfQpConfig:
    """Gains and limits of the RES-CLF QP."""

    epsilon: float = 50.0  # RES-CLF rate (the chapter's epsilon; the source's 50), see clf.py
    relaxation_weight: float = 10.0  # p of eq. (35) on delta^2 (the source's 10)
    # p_1 on delta >= 0 (an exact penalty, beyond eq. 35): with delta^2 alone the relaxation is
    # nearly free near eta = 0 (delta ~ |eta|^2 costs |eta|^4, tracking costs |eta|^2) and the
    # outputs settle on an error floor. Above the constraint's multiplier (~2 sqrt(3) epsilon^2 /
    # sqrt(3) ~ 2 epsilon^2 here) the CLF holds exactly whenever it can.
    relaxation_linear_weight: float = 1e5
    torque_limit: float = 30.0  # |u| bound inside the QP [N m] (the source's QP used 30)
    min_normal_force: float = 5.0  # F_z lower bound per supporting sole [N] (source)
    friction: float = 0.7  # mu of the friction rows, below the model's 1.0 for margin
    zmp_back: float = -0.05  # ZMP bound behind the sole point, along x [m] (source: -0.05)
    zmp_front: float = 0.15  # ZMP bound in front of the sole point [m] (source: +0.15)
    contact_damping: float = 20.0  # k_d of the contact rows [1/s]: pulls sole velocity to 0
    torque_regularization: float = 1e-7  # r_u [(m/s^2)^2 / (N m)^2]: 1 N m costs ~ 1e-7 m/s^2
    force_regularization: float = 1e-7  # r_F [(m/s^2)^2 / N^2]
    internal_force_regularization: float = 1e-3  # on the internal forces only [(m/s^2)^2 / N^2]
    solver: str = "clarabel"  # "osqp" or "clarabel"

    def __post_init__(self):
        for name in ("epsilon", "relaxation_weight", "torque_limit", "friction"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ClfQpConfig.{name} must be positive, got {getattr(self, name)}")
        if not self.zmp_back < self.zmp_front:
            raise ValueError(
                f"ClfQpConfig: zmp_back ({self.zmp_back}) must be below zmp_front "
                f"({self.zmp_front})"
            )


@dataclasses.dataclass
class ClfQpSolution:
    u: np.ndarray  # (nu,) joint torques [N m]
    wrenches: dict[str, np.ndarray]  # sole -> (Fx, Fz, My) planned by the QP
    delta: float  # the CLF relaxation, in units of V / lambda_max(P_eps) per second
    V: float  # the CLF value
    v_dot: np.ndarray  # the planned generalized accelerations
    result: QpResult


def wrench_rows(
    friction: float, min_normal_force: float, zmp_back: float, zmp_front: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, lb, ub) on one sole's (Fx, Fz, My): normal force, friction and ZMP (eq. 21).

    ZMP about the sole point: x_z = -My / Fz, so zmp_back <= x_z <= zmp_front reads
    My + zmp_back Fz <= 0 and -My - zmp_front Fz <= 0 for Fz > 0.
    """
    A = np.array(
        [
            [0.0, 1.0, 0.0],  # Fz >= F_min
            [1.0, -friction, 0.0],  # Fx - mu Fz <= 0
            [-1.0, -friction, 0.0],  # -Fx - mu Fz <= 0
            [0.0, zmp_back, 1.0],  # My + x^- Fz <= 0
            [0.0, -zmp_front, -1.0],  # -My - x^+ Fz <= 0
        ]
    )
    lb = np.array([min_normal_force, -np.inf, -np.inf, -np.inf, -np.inf])
    ub = np.array([np.inf, 0.0, 0.0, 0.0, 0.0])
    return A, lb, ub


def _null_space(M: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis of the null space of M (columns)."""
    _, sigma, Vt = np.linalg.svd(M)
    rank = int(np.sum(sigma > tol * max(1.0, sigma[0])))
    return Vt[rank:].T


class ClfQp:
    """The CLF-QP of one robot, one ParametricQp per contact mode, built once.

    Args:
        config: gains and limits.
        B: the actuation matrix (nv, nu).
        modes: the contact modes to prepare, each a tuple of sole names in contact.
        num_outputs: for each mode, the number of outputs it tracks.
    """

    def __init__(
        self,
        config: ClfQpConfig,
        B: np.ndarray,
        modes: dict[tuple[str, ...], int],
    ):
        self.config = config
        self.B = B
        self.nv, self.nu = B.shape
        self._qps: dict[tuple[str, ...], ParametricQp] = {}
        self._clfs: dict[tuple[str, ...], ResClf] = {}
        self._wrench = wrench_rows(
            config.friction, config.min_normal_force, config.zmp_back, config.zmp_front
        )
        self._templates: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._regularization: dict[tuple[str, ...], np.ndarray] = {}
        for stance, k in modes.items():
            n = self.nu + WRENCH_SIZE * len(stance) + 1
            num_ineq = 2 + self.nu + len(self._wrench[1]) * len(stance)
            self._qps[stance] = ParametricQp(
                n, num_ineq, WRENCH_SIZE * len(stance), config.solver, name="z"
            )
            self._clfs[stance] = ResClf(k, config.epsilon)
            self._templates[stance] = self._constant_rows(stance, n, num_ineq)
            self._regularization[stance] = 2.0 * np.diag(
                [config.torque_regularization] * self.nu
                + [config.force_regularization] * (n - 1 - self.nu)
            )

    def _constant_rows(self, stance, n, num_ineq):
        """The inequality rows that never change: torque limits and the wrench rows."""
        cfg, nu = self.config, self.nu
        A_in = np.zeros((num_ineq, n))
        lb = np.full(num_ineq, -np.inf)
        ub = np.full(num_ineq, np.inf)
        A_in[1, -1], lb[1] = 1.0, 0.0  # delta >= 0
        A_in[2 : 2 + nu, :nu] = np.eye(nu)
        lb[2 : 2 + nu], ub[2 : 2 + nu] = -cfg.torque_limit, cfg.torque_limit
        Aw, lbw, ubw = self._wrench
        row = 2 + nu
        for i in range(len(stance)):
            col = nu + WRENCH_SIZE * i
            A_in[row : row + len(lbw), col : col + WRENCH_SIZE] = Aw
            lb[row : row + len(lbw)], ub[row : row + len(lbw)] = lbw, ubw
            row += len(lbw)
        return A_in, lb, ub

    def num_variables(self, stance: tuple[str, ...]) -> int:
        return self._qps[stance].num_vars

    def solve(
        self,
        snap: RobotSnapshot,
        stance: tuple[str, ...],
        outputs: OutputStack,
        initial_guess: np.ndarray | None = None,
    ) -> ClfQpSolution:
        """One tick: builds the coefficients for `snap` and solves (eqs. 31-35)."""
        cfg, nu = self.config, self.nu
        qp, clf = self._qps[stance], self._clfs[stance]
        if outputs.num_outputs != clf.num_outputs:
            raise ValueError(
                f"mode {stance} tracks {clf.num_outputs} outputs, got {outputs.num_outputs}"
            )
        nc = WRENCH_SIZE * len(stance)
        n = nu + nc + 1
        J_c = np.vstack([snap.soles[leg].J for leg in stance])
        Jdv_c = np.concatenate([snap.soles[leg].Jdot_v for leg in stance])
        vdot_lin, vdot_0 = snap.accelerations(self.B, np.column_stack([self.B, J_c.T]))

        # Outputs: y_ddot - y_d_ddot = L_f + A u_bar.
        A = outputs.J @ vdot_lin
        L_f = outputs.J @ vdot_0 + outputs.Jdot_v - outputs.y_d_ddot
        eta = outputs.eta(snap.v)
        V, LfV, LgV = clf.evaluate(eta)

        H = np.zeros((n, n))
        f = np.zeros(n)
        H[:-1, :-1] = 2.0 * (A.T @ A)
        f[:-1] = 2.0 * (A.T @ L_f)
        H[:-1, :-1] += self._regularization[stance]
        if cfg.internal_force_regularization > 0 and len(stance) > 1:
            # The directions that move neither the outputs nor the soles (internal forces
            # between two feet): eq. (35) leaves them free; a weight on them alone fixes them
            # without biasing the tracking, and keeps first-order solvers (OSQP) conditioned.
            N = _null_space(np.vstack([A, J_c @ vdot_lin]))
            H[:-1, :-1] += 2.0 * cfg.internal_force_regularization * (N @ N.T)
        H[-1, -1] = 2.0 * cfg.relaxation_weight
        f[-1] = cfg.relaxation_linear_weight

        A_in, lb, ub = self._templates[stance]
        # RES-CLF (eq. 33): LgV A u_bar - delta <= -rate V - LfV - LgV L_f.
        # V is measured in units of its largest eigenvalue (V / lambda_max(P_eps) <= |eta|^2):
        # the raw row grows like epsilon^2, and an interior-point solver then misreads a
        # feasible QP as infeasible. delta is a rate of that normalized V.
        c = clf.normalization
        A_in[0, :-1] = c * (LgV @ A)
        A_in[0, -1] = -1.0
        ub[0] = -c * (clf.rate * V + LfV + LgV @ L_f)

        # Contact (eq. 34): J_c v_dot = -Jdot_v - k_d J_c v.
        A_eq = np.zeros((nc, n))
        A_eq[:, :-1] = J_c @ vdot_lin
        b_eq = -Jdv_c - cfg.contact_damping * (J_c @ snap.v) - J_c @ vdot_0

        qp.update(H, f, A_in, lb, ub, A_eq, b_eq)
        result = qp.solve(initial_guess)
        z = result.x
        u_bar = z[:-1]
        return ClfQpSolution(
            u=u_bar[:nu].copy(),
            wrenches={
                leg: u_bar[nu + WRENCH_SIZE * i : nu + WRENCH_SIZE * (i + 1)].copy()
                for i, leg in enumerate(stance)
            },
            delta=float(z[-1]),
            V=V,
            v_dot=vdot_lin @ u_bar + vdot_0,
            result=result,
        )
