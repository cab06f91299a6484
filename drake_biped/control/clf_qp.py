"""The RES-CLF QP with ZMP, torque, contact and normal-force constraints (eqs. 21-24, 31-35).

Contact is eliminated as in eq. (34): with the extended dynamics D v_dot + H = B u + J' F (the
line after eq. 24) and the supporting soles held still (J v_dot + Jdot_v = -k_d J v, the damping
keeps the equality consistent when a sole slips), both the accelerations and the contact wrenches
are affine in the torques (`contact_constrained_dynamics`):

    v_dot = V_u u + V_0,     F = F_u u + F_0,     F_i = [Fx, Fz, My] of sole i (world, about the
                                                   sole point below the ankle)

The outputs, in error coordinates (outputs.py), then read [e1_dot; e2_ddot] = L_f + A u (eqs. 4-5),
and the QP over z = [u; delta; ...] (named column blocks, `QpLayout`) is

    min  |A u + L_f|^2 + sum_i (p_i delta_i^2 + p_1,i delta_i) + r_u |u|^2   (eqs. 35, 57)
    s.t. L_f V + L_g V (L_f + A u) <= -rate V + delta,  delta >= 0      (eq. 33, clf.py)
         one more row and slack per further CLF term (eq. 59: ClfTerm)
         |u| <= u_max
         F_z >= F_min,  |F_x| <= mu F_z                                  (normal force, friction)
         x_z^- <= -M_y / F_z <= x_z^+ for each sole                        (eq. 21, linear in F)

Two additions to eq. (35): p_1 delta (an exact penalty, see ClfQpConfig) and r_u |u|^2, which
picks the torques among those that give the same motion (in double support three directions of
u only squeeze the ground between the feet) and keeps the QP strictly convex. With the output
CLF alone: seven variables and no equality rows: small, well scaled, fast.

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

from drake_biped.control import compiled
from drake_biped.control.clf import RATE_CONVENTIONS, ResClf
from drake_biped.control.outputs import OutputStack
from drake_biped.control.qp import ParametricQp, QpResult
from drake_biped.control.qp_layout import QpLayout
from drake_biped.control.robot_model import RobotSnapshot

WRENCH_SIZE = 3  # (Fx, Fz, My) in the plane
SOURCE_ZMP_BOUNDS = (-0.05, 0.15)  # the source's ZMP bounds about the sole point [m]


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
    # |u| bound inside the QP [N m] (the source's QP used 30 on AMBER 3); None: the model's
    # effort limits (71.5 N m on amber3.urdf, 300 N m on amber3_human.urdf)
    torque_limit: float | None = None
    min_normal_force: float = 5.0  # F_z lower bound per supporting sole [N] (source)
    friction: float = 0.7  # mu of the friction rows, below the model's 1.0 for margin
    # Each sole's ZMP bounds of eq. 21 along x about the sole point [m]. None: the walk's own
    # (task.gait.zmp_back / zmp_front, what the MPC plans within), or SOURCE_ZMP_BOUNDS standing;
    # given, a walk's must lie within them.
    zmp_back: float | None = None
    zmp_front: float | None = None
    contact_damping: float = 20.0  # k_d of the contact rows [1/s]: pulls sole velocity to 0
    torque_regularization: float = 1e-6  # r_u [(m/s^2)^2 / (N m)^2]
    # "daqp" (the default: no failure on the recorded QPs or the walks, the fastest; README
    # "Timing"), "clarabel" (the fallback of a failed DAQP tick) or "osqp"
    solver: str = "daqp"
    clarabel_refinement: bool = False  # Clarabel's iterative refinement (see ClfQp)
    # The QP solved scaled (qp.equilibrate, ParametricQp's scale)? None: the solver's default
    # (qp.DEFAULT_SCALE: DAQP and OSQP scaled, Clarabel with its own scaling)
    scaled_qp: bool | None = None

    def __post_init__(self):
        for name in ("epsilon", "relaxation_weight", "torque_limit", "friction"):
            if name == "torque_limit" and self.torque_limit is None:
                continue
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
        if None not in (self.zmp_back, self.zmp_front) and not self.zmp_back < self.zmp_front:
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
    # [V_u V_0] (nv, nu + 1) and [F_u F_0] (3 k, nu + 1), the arrays the four fields view:
    # one product with either gives a map's torque columns and constant at once.
    V: np.ndarray | None = None
    F: np.ndarray | None = None

    @classmethod
    def of(cls, sol: np.ndarray, nv: int) -> "ContactDynamics":
        """The dynamics of the KKT solution [V_u V_0; F_u F_0] (views, no copies)."""
        V, F = sol[:nv], sol[nv:]
        return cls(V[:, :-1], V[:, -1], F[:, :-1], F[:, -1], V, F)  # (positional: cheaper)


class _KktWorkspace:
    """The KKT system of eq. (34) for one contact mode, solved in compiled code
    (compiled.contact_dynamics: LAPACK's gesv, np.linalg.solve's call and numbers):

    [ M  -J' ] [ V_u  V_0 ]   [ B   -H                  ]
    [ J   0  ] [ F_u  F_0 ] = [ 0   -(Jdot_v + k_d J v) ]

    A singular system (a stretched knee makes the contact Jacobian lose rank) gets the
    least-squares solution.
    """

    def __init__(self, B: np.ndarray, num_contact_rows: int):
        nv, nu = B.shape
        n = nv + num_contact_rows
        self.B, self.nv, self.nu = B, nv, nu
        order = compiled.KKT_ORDER
        self.kkt, self.rhs = np.zeros((n, n), order=order), np.zeros((n, nu + 1), order=order)
        self._lu = np.zeros((n, n), order=order)  # overwritten by the LU factors
        self._ints, self._ipiv = np.zeros(3, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self._empty = (np.zeros((0, nv)), np.zeros(0))

    def solve(self, snap: RobotSnapshot, stance: tuple[str, ...], contact_damping: float):
        """[V_u V_0; F_u F_0] of `snap`, a new array (a solution keeps its dynamics)."""
        inputs, sol = self.inputs(snap, stance, contact_damping)
        if compiled.contact_dynamics(*inputs):
            return sol
        return self.least_squares()

    def inputs(self, snap: RobotSnapshot, stance: tuple[str, ...], contact_damping: float):
        """(compiled.contact_dynamics's arguments, its solution array: a new one)."""
        J, Jdv = snap.contact_rows(stance) if stance else self._empty
        sol = np.empty(self.rhs.shape, order=compiled.KKT_ORDER)
        return (
            snap.M, snap.bias, J, Jdv, snap.v, contact_damping, self.B, self.kkt, self.rhs,
            self._lu, sol, self._ints, self._ipiv,
        ), sol  # fmt: skip

    def least_squares(self) -> np.ndarray:
        """The least-squares solution of the system last filled (a singular one)."""
        return np.linalg.lstsq(self.kkt, self.rhs, rcond=None)[0]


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
    sol = _KktWorkspace(B, WRENCH_SIZE * len(stance)).solve(snap, stance, contact_damping)
    return ContactDynamics.of(sol, B.shape[0])


@dataclasses.dataclass
class ClfProblem:
    """What one tick asks of the CLF-QP: the supporting soles, the outputs, the caps.

    Attributes:
        stance: the supporting soles (a mode given to ClfQp).
        outputs: the tracked outputs in error coordinates (outputs.py).
        fz_max: per supporting sole, a cap on its normal force [N] (contact switching).
        targets: inputs of further CLF terms by their slack's name (e.g. the desired angular
            momentum of eq. 55 for a term with slack "delta_k").
    """

    stance: tuple[str, ...]
    outputs: OutputStack
    fz_max: dict[str, float] | None = None
    targets: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class ClfRow:
    """One CLF term's row in the solver's units, a u - s <= ub with s >= 0, its value V, the
    cost of its slack, 1/2 slack_hessian s^2 + slack_linear s, the slack's raw value per unit
    of s (`slack_scale`), and its cost on u, 1/2 u'H_u u + f_u'u (or None)."""

    V: float
    a: np.ndarray  # (nu,)
    ub: float
    slack_hessian: float
    slack_linear: float
    slack_scale: float = 1.0
    H_u: np.ndarray | None = None  # (nu, nu)
    f_u: np.ndarray | None = None


class ClfTerm:
    """A Lyapunov condition of the QP with its own slack (eqs. 33, 58, 59).

    A term brings one row `a u - slack <= ub` (with slack >= 0) and the slack's cost (eq. 57:
    p_i delta_i^2, and an exact penalty if it wants one); the output CLF also brings the
    tracking cost of eq. 35. The QP's layout gives each term's slack a column named `slack`.
    """

    slack: str = "delta"

    def row(self, snap: RobotSnapshot, dyn: ContactDynamics, problem: ClfProblem) -> ClfRow:
        raise NotImplementedError


class OutputClf(ClfTerm):
    """The RES-CLF of the tracked outputs (eqs. 5-7, 29-35), slack `delta` (delta_1 of eq. 58).

    With [e1_dot; e2_ddot] = L_f + A u (A = J_e V_u, L_f = J_e V_0 + bias_e), the row is eq. 33,
    L_f V + L_g V (L_f + A u) <= -rate V + delta, normalized by lambda_max(P_eps); the cost is
    |A u + L_f|^2 (eq. 35).

    Args:
        config: epsilon and the relaxation weights.
        modes: per contact mode, its number of relative-degree-two outputs (or a pair
            (relative degree one, relative degree two)); the CLFs are built here, once.
    """

    slack = "delta"

    def __init__(self, config: ClfQpConfig, modes: dict):
        self._clfs: dict[tuple[str, ...], ResClf] = {}
        self._relaxation: dict[tuple[str, ...], tuple[float, float]] = {}
        for stance, k in modes.items():
            k1, k2 = (0, k) if isinstance(k, int) else k
            self._clfs[stance] = clf = ResClf(k2, config.epsilon, config.clf_rate, num_rd1=k1)
            # The relaxation's cost in the solver's delta_n = c delta (module docstring).
            c = clf.normalization
            self._relaxation[stance] = (
                2.0 * config.relaxation_weight / c**2,
                config.exact_penalty * clf.max_multiplier / c,
            )
        self._scratch: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray]] = {}
        # per mode: the CLF, its sizes and output_clf's constant arguments (looked up once)
        self._kernel_args = {
            stance: (
                clf,
                (clf.num_rd1, clf.num_outputs),
                (clf.P, clf._PF, clf._PG2, clf.rate, clf.normalization),
            )
            for stance, clf in self._clfs.items()
        }

    def clf(self, stance: tuple[str, ...]) -> ResClf:
        return self._clfs[stance]

    def write(self, dyn: ContactDynamics, problem: ClfProblem, reg, H_uu, f_u, a):
        """The row and cost into the caller's arrays (compiled.output_clf): H_uu = reg + 2 A'A,
        f_u = 2 A'L_f (the tracking cost |A u + L_f|^2 of eq. 35) and the row's a; returns
        (V, the row's bound)."""
        # [A L_f] = J_e [V_u V_0] + [0 bias_e]: the torque columns and the constant at once.
        V_dyn = dyn.V if dyn.V is not None else np.column_stack([dyn.V_u, dyn.V_0])
        inputs, scratch = self.inputs(problem, V_dyn.shape[1])
        # RES-CLF (eq. 33): LgV A u - delta <= -rate V - LfV - LgV L_f.
        # V is measured in units of its largest eigenvalue (V / lambda_max(P_eps) <= |eta|^2):
        # the raw row grows like epsilon^2, and an interior-point solver then misreads a
        # feasible QP as infeasible. The solver's delta is a rate of that normalized V.
        return compiled.output_clf(*inputs[:3], V_dyn, *inputs[3:], reg, H_uu, f_u, a, *scratch)

    def inputs(self, problem: ClfProblem, num_columns: int) -> tuple[tuple, tuple]:
        """compiled.output_clf's inputs but the dynamics (J_e, bias_e, eta, then the CLF's P,
        PF, PG2, rate and normalization) and its scratch (AL, g) for [V_u V_0] of
        `num_columns` columns, after checking the outputs' sizes against the mode's CLF."""
        clf, sizes, constants = self._kernel_args[problem.stance]
        outputs = problem.outputs
        if (outputs.num_rd1, outputs.num_outputs) != sizes:
            raise ValueError(
                f"mode {problem.stance} tracks {clf.num_rd1} + {clf.num_outputs} outputs "
                f"(relative degree one + two), got {outputs.num_rd1} + {outputs.num_outputs}"
            )
        scratch = self._scratch.get(problem.stance)
        if scratch is None or scratch[0].shape != (outputs.J.shape[0], num_columns):
            AL, g = np.empty((outputs.J.shape[0], num_columns)), np.empty(num_columns)
            scratch = self._scratch[problem.stance] = (AL, g)
        return (outputs.J, outputs.bias, outputs.eta, *constants), scratch

    def row(self, snap: RobotSnapshot, dyn: ContactDynamics, problem: ClfProblem) -> ClfRow:
        nu = dyn.V_u.shape[1]
        H_u, f_u, a = np.empty((nu, nu)), np.empty(nu), np.empty(nu)
        V, ub = self.write(dyn, problem, np.zeros((nu, nu)), H_u, f_u, a)
        p, p_1 = self._relaxation[problem.stance]
        clf = self._clfs[problem.stance]
        return ClfRow(
            V=V,
            a=a,
            ub=ub,
            slack_hessian=p,
            slack_linear=p_1,
            slack_scale=1.0 / clf.normalization,
            H_u=H_u,
            f_u=f_u,
        )


@dataclasses.dataclass
class ClfQpSolution:
    u: np.ndarray  # (nu,) joint torques [N m]
    delta: (
        float  # the output CLF's relaxation of eq. (33) [V/s] (the raw row's, the source's units)
    )
    V: float  # the output CLF's value
    result: QpResult
    dynamics: ContactDynamics
    stance: tuple[str, ...]
    slacks: dict[str, float] = dataclasses.field(default_factory=dict)  # every term's, raw
    values: dict[str, float] = dataclasses.field(default_factory=dict)  # every term's V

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

    @property
    def ok(self) -> bool:
        return self.result.ok


@dataclasses.dataclass
class ClfQpBlocks:
    """The CLF-QP of one tick over z (columns `layout`): min 1/2 z'Hz + f'z, lb <= A z <= ub."""

    H: np.ndarray
    f: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    dynamics: ContactDynamics
    stance: tuple[str, ...]
    values: dict[str, float]  # each term's V, by its slack's name
    layout: QpLayout
    slack_scales: dict[str, float]  # each slack's raw value per unit of the solver's
    slack_cols: dict[str, int]  # each slack's column (layout.index, looked up once)

    def __post_init__(self):
        self._u = self.layout["u"]  # looked up once

    @property
    def V(self) -> float:
        return self.values["delta"]

    def solution(self, result: QpResult, x: np.ndarray | None = None) -> ClfQpSolution:
        """The ClfQpSolution of `result`, or of x (this QP's columns) picked from a larger QP."""
        x = result.x if x is None else x
        scales, slacks = self.slack_scales, {}
        for name, col in self.slack_cols.items():
            slacks[name] = float(x[col]) * scales[name]
        values = self.values  # a new dict every assemble
        # (positional: u, delta, V, result, dynamics, stance, slacks, values)
        return ClfQpSolution(
            x[self._u].copy(), slacks["delta"], values["delta"], result, self.dynamics,
            self.stance, slacks, values,
        )  # fmt: skip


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

    Columns (`layout`): the torques "u", then one slack per CLF term (the output CLF's
    "delta" first). Rows (`row_layout(stance)`): per term its CLF row and slack >= 0, then
    the torque limits, then each supporting sole's wrench rows.

    Args:
        config: gains and limits.
        B: the actuation matrix (nv, nu).
        modes: the contact modes to prepare, each a tuple of sole names in contact, with the
            number of outputs the output CLF tracks in it (see OutputClf).
        terms: further CLF terms beside the output CLF (each with its own slack).
        torque_limits: |u| bounds per actuator [N m] (RobotModel.torque_limits); default
            config.torque_limit for all.
        zmp_bounds: (back, front) [m] for the config's None bounds: the walk's; default
            SOURCE_ZMP_BOUNDS.
    """

    def __init__(
        self,
        config: ClfQpConfig,
        B: np.ndarray,
        modes: dict[tuple[str, ...], int],
        terms: tuple[ClfTerm, ...] = (),
        torque_limits: np.ndarray | None = None,
        zmp_bounds: tuple[float, float] | None = None,
    ):
        self.config = config
        self.B = B
        fallback = zmp_bounds or SOURCE_ZMP_BOUNDS
        back = config.zmp_back if config.zmp_back is not None else fallback[0]
        front = config.zmp_front if config.zmp_front is not None else fallback[1]
        if not back < front:
            raise ValueError(f"ClfQp: the ZMP bound back ({back}) must be below front ({front})")
        self.zmp_bounds = (back, front)
        self.nv, self.nu = B.shape
        if torque_limits is None:
            if config.torque_limit is None:
                raise ValueError("ClfQp: give torque_limits (the model's) or config.torque_limit")
            torque_limits = np.full(self.nu, float(config.torque_limit))
        self.torque_limits = np.asarray(torque_limits, dtype=float)
        self.output_clf = OutputClf(config, modes)
        self.terms: tuple[ClfTerm, ...] = (self.output_clf, *terms)
        slacks = [t.slack for t in self.terms]
        self.layout = QpLayout([("u", self.nu)] + [(name, 1) for name in slacks])
        self._slack_cols = [self.layout.index(name) for name in slacks]
        self._slack_col_of = dict(zip(slacks, self._slack_cols, strict=True))
        self._qps: dict[tuple[str, ...], ParametricQp] = {}
        self._row_layouts: dict[tuple[str, ...], QpLayout] = {}
        self._row_indices: dict[tuple[str, ...], tuple[list[int], slice]] = {}
        self._u = self.layout["u"]
        self._wrench = wrench_rows(config.friction, config.min_normal_force, *self.zmp_bounds)
        self._templates: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._kkt: dict[tuple[str, ...], _KktWorkspace] = {}
        self._cost: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray]] = {}
        self._blocks: dict[tuple[str, ...], ClfQpBlocks] = {}
        self._views: dict[tuple[str, ...], tuple] = {}
        self._torque_regularization = 2.0 * config.torque_regularization * np.eye(self.nu)
        Aw, lbw, ubw = self._wrench
        self._stacked_wrench = {
            k: (np.kron(np.eye(k), Aw), np.tile(lbw, k), np.tile(ubw, k)) for k in (1, 2)
        }
        for stance in modes:
            rows = QpLayout(
                [(r, 1) for name in slacks for r in (f"clf_{name}", f"{name}_nonnegative")]
                + [("torque", self.nu), ("wrench", len(self._wrench[1]) * len(stance))]
            )
            self._row_layouts[stance] = rows
            # (each term's CLF row, the wrench rows): looked up once, not every tick
            clf_rows = [rows.index(f"clf_{name}") for name in slacks]
            self._row_indices[stance] = (clf_rows, rows["wrench"])
            # Clarabel ignores the initial guess (Drake passes none to it): the warm start
            # kept by the controller serves OSQP only.
            self._qps[stance] = ParametricQp(
                self.layout.size,
                rows.size,
                0,
                config.solver,
                name="z",
                solver_options=solver_options(config),
                scale=config.scaled_qp,
            )
            self._templates[stance] = self._constant_rows(rows)
            self._kkt[stance] = _KktWorkspace(B, WRENCH_SIZE * len(stance))
            n = self.layout.size
            self._cost[stance] = H, f = (np.zeros((n, n)), np.zeros(n))
            A_in, lb, ub = self._templates[stance]
            u, w = self._u, rows["wrench"]
            self._views[stance] = (  # what the compiled kernels write into (views)
                H[u, u], f[u], A_in[clf_rows[0], u], A_in[w, u], lb[w], ub[w],
                np.full(len(stance), np.inf),
            )  # fmt: skip

    def _constant_rows(self, rows: QpLayout):
        """Rows that never change (slack >= 0, torque limits), room for the others."""
        nu, layout = self.nu, self.layout
        A_in = np.zeros((rows.size, layout.size))
        lb = np.full(rows.size, -np.inf)
        ub = np.full(rows.size, np.inf)
        for term in self.terms:
            r, col = rows.index(f"clf_{term.slack}"), layout.index(term.slack)
            A_in[r, col] = -1.0  # a u - slack <= ub
            r = rows.index(f"{term.slack}_nonnegative")
            A_in[r, col], lb[r] = 1.0, 0.0
        torque = rows["torque"]
        A_in[torque, layout["u"]] = np.eye(nu)
        lb[torque], ub[torque] = -self.torque_limits, self.torque_limits
        return A_in, lb, ub

    def num_rows(self, stance: tuple[str, ...]) -> int:
        """The number of inequality rows `assemble` returns for `stance`."""
        return self._qps[stance].num_ineq

    def row_layout(self, stance: tuple[str, ...]) -> QpLayout:
        """The named row blocks of `stance`'s QP."""
        return self._row_layouts[stance]

    @property
    def modes(self) -> tuple[tuple[str, ...], ...]:
        return tuple(self._qps)

    def solve(self, snap: RobotSnapshot, problem: ClfProblem, initial_guess=None) -> ClfQpSolution:
        """One tick: builds the coefficients for `snap` and solves (eqs. 31-35).

        Args:
            snap: the robot's state, evaluated.
            problem: the tick's stance, outputs and caps.
            initial_guess: the warm start (this QP's columns; used by OSQP only).
        """
        blocks = self.assemble(snap, problem)
        qp = self._qps[problem.stance]
        qp.update(blocks.H, blocks.f, blocks.A, blocks.lb, blocks.ub)
        result = qp.solve(initial_guess)
        return blocks.solution(result)

    def assemble(self, snap: RobotSnapshot, problem: ClfProblem) -> ClfQpBlocks:
        """The QP's coefficients over `layout` (eqs. 31-35), for embedding in a larger QP
        (the unified QP of eq. 37) or solving here. The blocks object and its arrays are the
        mode's own, reused by the next call (the dynamics and values are new each call)."""
        cfg, stance = self.config, problem.stance
        kkt = self._kkt.get(stance)
        if kkt is None:
            raise ValueError(f"unknown contact mode {stance}: choose one of {list(self._qps)}")
        H, f = self._cost[stance]
        A_in, lb, ub = self._templates[stance]
        clf_rows, _ = self._row_indices[stance]
        H_uu, f_u, a_clf, A_w, lb_w, ub_w, caps = self._views[stance]
        # Each sole's cap on Fz (the first of its wrench rows) while switching contact.
        if problem.fz_max:
            for i, leg in enumerate(stance):
                caps[i] = max(problem.fz_max.get(leg, np.inf), cfg.min_normal_force)
        else:
            caps[:] = np.inf
        out, col, r = self.output_clf, self._slack_cols[0], clf_rows[0]
        H[col, col], f[col] = out._relaxation[stance]
        Aw, lbw, ubw = self._stacked_wrench[len(stance)]
        if len(self.terms) == 1:  # the output CLF alone: one compiled call, its kernels' numbers
            kkt_inputs, sol = kkt.inputs(snap, stance, cfg.contact_damping)
            clf_inputs, scratch = out.inputs(problem, self.nu + 1)
            solved, V, ub[r] = compiled.clf_assemble(
                *kkt_inputs, *clf_inputs, self._torque_regularization, H_uu, f_u, a_clf,
                *scratch, Aw, lbw, ubw, caps, A_w, lb_w, ub_w,
            )  # fmt: skip
            if solved:
                return self._blocks_of(stance, ContactDynamics.of(sol, self.nv), {"delta": V})
            dyn = ContactDynamics.of(kkt.least_squares(), self.nv)  # singular: as kkt.solve
        else:
            dyn = ContactDynamics.of(kkt.solve(snap, stance, cfg.contact_damping), self.nv)
        # The output CLF (always the first term) writes H_uu and f_u, the other terms add.
        V, ub[r] = out.write(dyn, problem, self._torque_regularization, H_uu, f_u, a_clf)
        values = {"delta": V}
        scales = {"delta": 1.0 / out.clf(stance).normalization}
        for term, col, r in zip(self.terms[1:], self._slack_cols[1:], clf_rows[1:], strict=True):
            row = term.row(snap, dyn, problem)
            values[term.slack], scales[term.slack] = row.V, row.slack_scale
            if row.H_u is not None:
                H_uu += row.H_u
                f_u += row.f_u
            H[col, col], f[col] = row.slack_hessian, row.slack_linear
            A_in[r, self._u] = row.a
            ub[r] = row.ub
        # Wrench rows of each sole, F_i = F_u,i u + F_0,i (eq. 21, friction, normal force):
        # the rows' block diagonal times [F_u F_0] gives the rows and offsets, each sole's
        # first row (Fz <= F_max) capped while switching contact.
        compiled.wrench_rows(Aw, lbw, ubw, dyn.F, caps, A_w, lb_w, ub_w)
        return self._blocks_of(stance, dyn, values, scales)

    def _blocks_of(self, stance, dyn, values, scales=None) -> ClfQpBlocks:
        """The mode's blocks object, with this call's dynamics, values and slack scales
        (None: the output CLF's alone)."""
        if scales is None:
            scales = {"delta": 1.0 / self.output_clf.clf(stance).normalization}
        H, f = self._cost[stance]
        A_in, lb, ub = self._templates[stance]
        blocks = self._blocks.get(stance)
        if blocks is None:
            blocks = self._blocks[stance] = ClfQpBlocks(
                H, f, A_in, lb, ub, dyn, stance, values, self.layout, scales, self._slack_col_of
            )
        else:
            blocks.dynamics, blocks.values, blocks.slack_scales = dyn, values, scales
        return blocks
