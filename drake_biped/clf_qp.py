"""The RES-CLF QP with ZMP, torque, contact and normal-force constraints (eqs. 21-24, 31-35).

Contact is eliminated as in eq. (34): with the extended dynamics D v_dot + H = B u + J' F (the
line after eq. 24) and the supporting soles held still (J v_dot + Jdot_v = -k_d J v, the damping
keeps the equality consistent when a sole slips), both the accelerations and the contact wrenches
are affine in the torques (`contact_constrained_dynamics`):

    v_dot = V_u u + V_0,     F = F_u u + F_0,     F_i = [Fx, Fz, My] of sole i (world, about the
                                                   sole point below the ankle)

The outputs then read y_ddot - y_d_ddot = L_f + A u (eq. 4 for the errors), and the QP over
z = [u; delta] is

    min  |A u + L_f|^2 + p delta^2 + p_1 delta + r_u |u|^2             (eq. 35, see below)
    s.t. L_f V + L_g V (L_f + A u) <= -rate V + delta,  delta >= 0      (eq. 33, clf.py)
         |u| <= u_max
         F_z >= F_min,  |F_x| <= mu F_z                                  (normal force, friction)
         x_z^- <= -M_y / F_z <= x_z^+ for each sole                        (eq. 21, linear in F)

Two additions to eq. (35): p_1 delta (an exact penalty, see ClfQpConfig) and r_u |u|^2, which
picks the torques among those that give the same motion (in double support three directions of
u only squeeze the ground between the feet) and keeps the QP strictly convex. Seven variables
and no equality rows: small, well scaled, fast.

Units of delta. The solver sees the CLF row divided by lambda_max(P_eps) (4331 at epsilon = 50;
see `assemble`), so its slack is delta_n = delta / lambda_max(P_eps). The weights are given in
the source's units, on the raw delta [V/s]: the cost p delta^2 + p_1 delta is
(p lambda_max^2) delta_n^2 + (p_1 lambda_max) delta_n, and solutions report the raw delta.
The exact penalty: delta = 0 is optimal whenever p_1 is at least the multiplier of the CLF row
in the QP without relaxation (the exact-penalty theorem: at delta = 0 the cost's slope p_1 must
pay for what relaxing the row would save). With no other row binding that multiplier is at most
clf.ResClf.max_multiplier (epsilon / 2 raw, (sqrt(3) / 2) epsilon^3 = 1.08e5 normalized at
epsilon = 50: it grows as epsilon^3 in the solver's units); p_1 = `exact_penalty` times it.
"""

import dataclasses

import numpy as np

from drake_biped.clf import RATE_CONVENTIONS, ResClf
from drake_biped.outputs import OutputStack
from drake_biped.qp import ParametricQp, QpResult
from drake_biped.robot_model import RobotSnapshot

WRENCH_SIZE = 3  # (Fx, Fz, My) in the plane


@dataclasses.dataclass
class ClfQpConfig:
    """Gains and limits of the RES-CLF QP."""

    epsilon: float = 50.0  # RES-CLF rate parameter (the chapter's epsilon; the source's 50)
    clf_rate: str = "theory"  # V_dot <= -rate V: clf.RATE_CONVENTIONS ("theory": c3 epsilon)
    # p of eq. (35) on delta^2, in the source's units: delta is the raw row's slack, a rate of V
    # [V/s] (the source's Hp = blkdiag(10, ...); the QP scales it to its normalized row).
    relaxation_weight: float = 10.0
    # p_1 delta, an exact penalty beside eq. (35), as a multiple of the CLF row's largest
    # multiplier (clf.ResClf.max_multiplier: epsilon / 2 in the source's units for "theory",
    # (sqrt(3) / 2) epsilon^3 in the normalized row). With p delta^2 alone the relaxation is nearly
    # free near eta = 0 (delta ~ |eta|^2 costs |eta|^4, tracking |eta|^2) and the outputs settle
    # on an error floor; with p_1 above the multiplier, delta = 0 is optimal whenever the CLF row
    # can hold with no other row binding. 0 turns it off.
    exact_penalty: float = 2.0
    torque_limit: float = 30.0  # |u| bound inside the QP [N m] (the source's QP used 30)
    min_normal_force: float = 5.0  # F_z lower bound per supporting sole [N] (source)
    friction: float = 0.7  # mu of the friction rows, below the model's 1.0 for margin
    zmp_back: float = -0.05  # ZMP bound behind the sole point, along x [m] (source: -0.05)
    zmp_front: float = 0.15  # ZMP bound in front of the sole point [m] (source: +0.15)
    contact_damping: float = 20.0  # k_d of the contact rows [1/s]: pulls sole velocity to 0
    torque_regularization: float = 1e-6  # r_u [(m/s^2)^2 / (N m)^2]
    solver: str = "clarabel"  # "osqp" or "clarabel"
    clarabel_refinement: bool = False  # Clarabel's iterative refinement (see ClfQp)

    def __post_init__(self):
        for name in ("epsilon", "relaxation_weight", "torque_limit", "friction"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ClfQpConfig.{name} must be positive, got {getattr(self, name)}")
        for name in (
            "exact_penalty",
            "min_normal_force",
            "contact_damping",
            "torque_regularization",
        ):
            if not getattr(self, name) >= 0:  # a negative regularization makes the QP nonconvex
                raise ValueError(f"ClfQpConfig.{name} must be >= 0, got {getattr(self, name)}")
        if self.clf_rate not in RATE_CONVENTIONS:
            raise ValueError(
                f"ClfQpConfig.clf_rate must be one of {', '.join(RATE_CONVENTIONS)}, "
                f"got {self.clf_rate!r}"
            )
        if not self.zmp_back < self.zmp_front:
            raise ValueError(
                f"ClfQpConfig: zmp_back ({self.zmp_back}) must be below zmp_front "
                f"({self.zmp_front})"
            )


@dataclasses.dataclass
class ContactDynamics:
    """v_dot = V_u u + V_0 and F = F_u u + F_0 with the supporting soles held (eq. 34)."""

    V_u: np.ndarray  # (nv, nu)
    V_0: np.ndarray  # (nv,)
    F_u: np.ndarray  # (3 k, nu), k soles in contact
    F_0: np.ndarray  # (3 k,)


def contact_constrained_dynamics(
    snap: RobotSnapshot, B: np.ndarray, stance: tuple[str, ...], contact_damping: float
) -> ContactDynamics:
    """Eq. (34): the accelerations and contact wrenches as affine functions of the torques.

    The dynamics M v_dot + H = B u + J' F with the contact condition J v_dot + Jdot_v = -k_d J v
    form one linear system in (v_dot, F), solved once for the torques' columns and the constant:

        [ M  -J' ] [ v_dot ]   [ B u - H               ]
        [ J   0  ] [ F     ] = [ -(Jdot_v + k_d J v)   ]

    (the same as eq. 34's F = -Xi^-1 (J M^-1 (B u - H) + Jdot_v + k_d J v), Xi = J M^-1 J').
    """
    nv, nu = B.shape
    if not stance:
        sol = np.linalg.solve(snap.M, np.column_stack([B, -snap.bias]))
        return ContactDynamics(sol[:, :nu], sol[:, nu], np.zeros((0, nu)), np.zeros(0))
    J, Jdv = snap.contact_rows(stance)
    nc = J.shape[0]
    kkt = np.zeros((nv + nc, nv + nc))
    kkt[:nv, :nv] = snap.M
    kkt[:nv, nv:] = -J.T
    kkt[nv:, :nv] = J
    rhs = np.zeros((nv + nc, nu + 1))
    rhs[:nv, :nu] = B
    rhs[:nv, nu] = -snap.bias
    rhs[nv:, nu] = -(Jdv + contact_damping * (J @ snap.v))
    try:
        sol = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        # A stretched knee makes the contact Jacobian lose rank: take the least-squares wrench.
        sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    return ContactDynamics(V_u=sol[:nv, :nu], V_0=sol[:nv, nu], F_u=sol[nv:, :nu], F_0=sol[nv:, nu])


@dataclasses.dataclass
class ClfQpSolution:
    u: np.ndarray  # (nu,) joint torques [N m]
    delta: float  # the CLF relaxation of eq. (33) [V/s] (the raw row's, the source's units)
    V: float  # the CLF value
    result: QpResult
    dynamics: ContactDynamics
    stance: tuple[str, ...]

    @property
    def wrenches(self) -> dict[str, np.ndarray]:
        """sole -> (Fx, Fz, My) the QP plans (computed on demand: the tick needs only u)."""
        F = self.dynamics.F_u @ self.u + self.dynamics.F_0
        return {
            leg: F[WRENCH_SIZE * i : WRENCH_SIZE * (i + 1)] for i, leg in enumerate(self.stance)
        }

    @property
    def v_dot(self) -> np.ndarray:
        """The planned generalized accelerations."""
        return self.dynamics.V_u @ self.u + self.dynamics.V_0


@dataclasses.dataclass
class ClfQpBlocks:
    """The CLF-QP of one tick over z = [u; delta]: min 1/2 z'Hz + f'z, lb <= A z <= ub."""

    H: np.ndarray
    f: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    dynamics: ContactDynamics
    stance: tuple[str, ...]
    V: float
    nu: int
    delta_scale: float  # raw delta [V/s] per unit of the solver's (normalized) delta

    def solution(self, result: QpResult, u: np.ndarray | None = None, delta=None):
        """The ClfQpSolution of `result` (or of given u and the solver's delta from a larger QP)."""
        u = result.x[: self.nu].copy() if u is None else u
        delta = float(result.x[-1]) if delta is None else float(delta)
        return ClfQpSolution(
            u, delta * self.delta_scale, self.V, result, self.dynamics, self.stance
        )


def solver_options(config: ClfQpConfig) -> dict:
    """Options of the CLF-QP's solver (and the unified QP's, which embeds it).

    Clarabel's iterative refinement polishes each KKT solve: here it costs a third to a half of
    the solve (CLF-QP ~120 -> ~85 us, unified ~400 -> ~220 us) and changes nothing measurable for
    the worse (standing drift, walking tracking alike, no failures; double-support torque chatter
    lower without it: README "Timing"). Clarabel's yes/no options are ints (drake 1.58 rejects
    a double).
    """
    if config.solver == "clarabel" and not config.clarabel_refinement:
        return {"iterative_refinement_enable": 0}
    return {}


def wrench_rows(
    friction: float, min_normal_force: float, zmp_back: float, zmp_front: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, lb, ub) on one sole's (Fx, Fz, My): normal force, friction and ZMP (eq. 21).

    ZMP about the sole point: x_z = -My / Fz, so zmp_back <= x_z <= zmp_front reads
    My + zmp_back Fz <= 0 and -My - zmp_front Fz <= 0 for Fz > 0.
    """
    A = np.array(
        [
            [0.0, 1.0, 0.0],  # Fz <= F_max (a cap set each tick; +inf unless switching contact)
            [0.0, 1.0, 0.0],  # Fz >= F_min
            [1.0, -friction, 0.0],  # Fx - mu Fz <= 0
            [-1.0, -friction, 0.0],  # -Fx - mu Fz <= 0
            [0.0, zmp_back, 1.0],  # My + x^- Fz <= 0
            [0.0, -zmp_front, -1.0],  # -My - x^+ Fz <= 0
        ]
    )
    lb = np.array([-np.inf, min_normal_force, -np.inf, -np.inf, -np.inf, -np.inf])
    ub = np.array([np.inf, np.inf, 0.0, 0.0, 0.0, 0.0])
    return A, lb, ub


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
        self._relaxation: dict[tuple[str, ...], tuple[float, float]] = {}
        self._wrench = wrench_rows(
            config.friction, config.min_normal_force, config.zmp_back, config.zmp_front
        )
        self._templates: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._torque_regularization = 2.0 * config.torque_regularization * np.eye(self.nu)
        Aw, lbw, ubw = self._wrench
        self._stacked_wrench = {
            k: (np.kron(np.eye(k), Aw), np.tile(lbw, k), np.tile(ubw, k)) for k in (1, 2)
        }
        for stance, k in modes.items():
            n = self.nu + 1
            num_ineq = 2 + self.nu + len(self._wrench[1]) * len(stance)
            self._qps[stance] = ParametricQp(
                n, num_ineq, 0, config.solver, name="z", solver_options=self._solver_options()
            )
            self._clfs[stance] = clf = ResClf(k, config.epsilon, config.clf_rate)
            # The relaxation's cost in the solver's delta_n = c delta (module docstring).
            c = clf.normalization
            self._relaxation[stance] = (
                2.0 * config.relaxation_weight / c**2,
                config.exact_penalty * clf.max_multiplier / c,
            )
            self._templates[stance] = self._constant_rows(stance, n, num_ineq)

    def _solver_options(self) -> dict:
        return solver_options(self.config)

    def _constant_rows(self, stance, n, num_ineq):
        """Rows that never change (delta >= 0, torque limits), room for the others."""
        cfg, nu = self.config, self.nu
        A_in = np.zeros((num_ineq, n))
        lb = np.full(num_ineq, -np.inf)
        ub = np.full(num_ineq, np.inf)
        A_in[1, -1], lb[1] = 1.0, 0.0  # delta >= 0
        A_in[2 : 2 + nu, :nu] = np.eye(nu)
        lb[2 : 2 + nu], ub[2 : 2 + nu] = -cfg.torque_limit, cfg.torque_limit
        return A_in, lb, ub

    def num_rows(self, stance: tuple[str, ...]) -> int:
        """The number of inequality rows `assemble` returns for `stance`."""
        return self._qps[stance].num_ineq

    def solve(
        self,
        snap: RobotSnapshot,
        stance: tuple[str, ...],
        outputs: OutputStack,
        initial_guess: np.ndarray | None = None,
        fz_max: dict[str, float] | None = None,
    ) -> ClfQpSolution:
        """One tick: builds the coefficients for `snap` and solves (eqs. 31-35).

        Args:
            snap: the robot's state, evaluated.
            stance: the supporting soles (a mode given to the constructor).
            outputs: the tracked outputs and their targets.
            initial_guess: the warm start [u; delta].
            fz_max: per supporting sole, a cap on its normal force [N] (contact switching).
        """
        blocks = self.assemble(snap, stance, outputs, fz_max)
        qp = self._qps[stance]
        qp.update(blocks.H, blocks.f, blocks.A, blocks.lb, blocks.ub)
        result = qp.solve(initial_guess)
        return blocks.solution(result)

    def assemble(
        self,
        snap: RobotSnapshot,
        stance: tuple[str, ...],
        outputs: OutputStack,
        fz_max: dict[str, float] | None = None,
    ) -> "ClfQpBlocks":
        """The QP's coefficients over z = [u; delta] (eqs. 31-35), for embedding in a larger QP
        (the unified QP of eq. 37) or solving here. The arrays are reused by the next call."""
        cfg, nu = self.config, self.nu
        clf = self._clfs[stance]
        if outputs.num_outputs != clf.num_outputs:
            raise ValueError(
                f"mode {stance} tracks {clf.num_outputs} outputs, got {outputs.num_outputs}"
            )
        dyn = contact_constrained_dynamics(snap, self.B, stance, cfg.contact_damping)

        # Outputs: y_ddot - y_d_ddot = L_f + A u.
        A = outputs.J @ dyn.V_u
        L_f = outputs.J @ dyn.V_0 + outputs.Jdot_v - outputs.y_d_ddot
        eta = outputs.eta(snap.v)
        V, LfV, LgV = clf.evaluate(eta)

        n = nu + 1
        H = np.zeros((n, n))
        f = np.zeros(n)
        H[:nu, :nu] = 2.0 * (A.T @ A) + self._torque_regularization
        f[:nu] = 2.0 * (A.T @ L_f)
        H[-1, -1], f[-1] = self._relaxation[stance]

        A_in, lb, ub = self._templates[stance]
        # RES-CLF (eq. 33): LgV A u - delta <= -rate V - LfV - LgV L_f.
        # V is measured in units of its largest eigenvalue (V / lambda_max(P_eps) <= |eta|^2):
        # the raw row grows like epsilon^2, and an interior-point solver then misreads a
        # feasible QP as infeasible. The solver's delta is a rate of that normalized V.
        c = clf.normalization
        A_in[0, :nu] = c * (LgV @ A)
        A_in[0, -1] = -1.0
        ub[0] = -c * (clf.rate * V + LfV + LgV @ L_f)
        # Wrench rows of each sole, F_i = F_u,i u + F_0,i (eq. 21, friction, normal force).
        # One product for all soles: the wrench rows' block diagonal times F_u and F_0.
        Aw, lbw, ubw = self._stacked_wrench[len(stance)]
        offset = Aw @ dyn.F_0
        A_in[2 + nu :, :nu] = Aw @ dyn.F_u
        lb[2 + nu :], ub[2 + nu :] = lbw - offset, ubw - offset
        if fz_max:
            m = len(self._wrench[1])
            for i, leg in enumerate(stance):  # row 0 of each sole's block: Fz <= F_max
                cap = max(fz_max.get(leg, np.inf), cfg.min_normal_force)
                ub[2 + nu + m * i] = cap - offset[m * i]

        return ClfQpBlocks(H, f, A_in, lb, ub, dyn, stance, V, nu, 1.0 / c)
