"""The unified QP of eq. 37: LIPM-MPC pattern generation and the RES-CLF-QP in one QP.

Decision variables [u; U; delta]: the joint torques u [N m] (nu), the MPC's ZMP rates U [m/s]
over its N samples and the CLF relaxation delta (the solver works in other coordinates of U:
see Conditioning). The blocks are the two problems the project already builds, embedded as they
are:

    min  1/2 z' diag(H_CLF, H_p, p) z + [f_CLF; f_p; p_1]' z                 (eq. 37, cost)
    s.t. CLF-QP rows over [u; delta]   (ClfQp.assemble: eq. 33, torque, wrench rows, eq. 21)
         MPC rows over U               (build_mpc_problem: ZMP bounds eq. 28, r = 0 or the
                                        terminal equalities)
         (z0/g)(L_f^2 x_c + L_f L_g x_c u) - x_c = -x_z                       (synthesis, eq. 25)

H_CLF, f_CLF and p come from `ClfQp.assemble` with COM x dropped from the CLF outputs (the
chapter's first change: COM x is planned, not tracked); H_p, f_p from `build_mpc_problem`. The
MPC's initial state is [x_c, xdot_c] of the full model (measured) and the LIPM's own ZMP x_z0 (the
chapter's third change: no ZMP feedback), which the caller keeps and advances by one control tick
with U_0 after each solve (`UnifiedQpSolution.next_zmp_state`).

Which x_z enters the synthesis equality (`SYNTHESIS_ZMP`). The LIPM's acceleration at t0,
omega^2 (x_c - x_z0), does not depend on U under zero-order hold, so eq. 37 read with the current
ZMP state decouples into two QPs; the chapter says the equality lets "the pattern generation plan
the COM with the acceleration feedback from full dynamics", which needs U in it. We take the
LIPM's ZMP one control tick h ahead,

    x_z = x_z0 + h U_0     ("next_tick", default),

the value the LIPM's ZMP state takes at the next tick, when the held torques act: the full model
is asked for the acceleration the LIPM has over that tick, time-consistently, and U_0 is coupled
to u (weakly, with weight h). The alternatives are options for comparison: "current" (x_z0, no
coupling) and "first_sample" (x_z1 = x_z0 + dT U_0, the first predicted sample of eq. 27, the
literal reading of X_z). The last asks the full model now for the acceleration of a ZMP dT = 0.1 s
ahead of the LIPM's own state: on the LIPM alone, re-planned every 1 ms, that loop leaves the
MPC's feasible set within 7-10 s of walking, and AMBER 3 falls at 7.9 s; "next_tick" and
"current" walk to the end, alike (README, "Unified QP vs separate MPC + CLF-QP").

"source" is the authors' MATLAB (calcEOM_Case8_1_bc.m, case 'QP-OCLF'): its synthesis row
[0, LgLf_xcomA, 9.81/y0(2), 0 ...] = -LfLf_xcomA + 9.81/y0(2) x_c puts the first ZMP rate U_1
[m/s] where the ZMP [m] belongs, xddot_c = omega^2 (x_c - U_1), and its MPC starts from
plan_IC = [x_c; xdot_c; x_c], the ZMP state set to the COM every tick. Here: x_z0 = x_c (the
caller's ZMP state is ignored) and x_z = x_z0 + (1 s) U_0, a lead of SOURCE_ZMP_LEAD = 1 s
(against h = 1 ms for next_tick and dT = 0.1 s for first_sample), so xddot_c = -omega^2 (1 s) U_0.
(The source's x_c is measured from an output offset y0(1) and its slot holds U_1 alone; keeping
x_z0 makes the reading independent of that origin.)

The MPC's equality rows, hard or priced (`capture_penalty`, default None: hard). After a push
the MPC block alone can have no feasible plan: r = 0 (or the terminal rows) asks for a capture
point at the horizon's end that the ZMP bounds over the horizon cannot reach (the footholds are
fixed), and the whole QP then fails whatever the torques (studies/unified_infeasibility.py).
With a penalty p [1/m] each such row gets slacks s+, s- >= 0 (row + s+ - s- = its value) and the
cost p (s+ + s-): an exact penalty, so while p exceeds the row's multiplier the solution is the
hard one, and past it the plan comes as close to the condition as the bounds let it (the
solution's `capture_slack`, s+ - s-, says by how much). Its columns carry no quadratic cost
(a semidefinite Hessian): Clarabel and OSQP take it as it is; DAQP solved the soft QP of
tests/test_unified_capture_penalty.py directly (no fallback), and where it does not, its tick
falls back to Clarabel.

On the sample grid (`on_grid`, task.mpc_on_grid; default off: the chapter's MPC, its samples at t +
k dT, the grid moving with every tick). Re-planned every 1 ms off the MPC's 0.1 s grid, the MPC
block loses its feasible set after a push where, on the LIPM alone, the same MPC re-planned on its
grid does not (README, "The unified QP: its QP fails"; diagrams/studies/unified_infeasibility.py).
With the option the samples stay on the grid k dT: the first ends at the next grid point, t_1 = t +
tau, or at the one after when that is under `grid_min_first` away (default half a tick, the study's
`aligned_plan`: tau in [h / 2, dT]; dT / 2 gives tau in [dT / 2, 3 dT / 2)), the others dT apart
(lipm_mpc_problem.grid_first_sample; build_mpc_problem's first_duration is the reference). tau
enters eq. 27 through the LIPM's transition over the first sample alone, x_1 = A(tau) x0 + B(tau)
u_0 (eq. 26 or its zero-order hold), so each tick's maps are a small product of A(tau), B(tau)
(compiled_unified.grid_maps; nothing rebuilt): the free responses of lam^-N xi_N and zeta_N (r = 0,
the terminal rows, the COM goal; the discount follows the horizon, 1 / (lam^{N-1} lam(tau))), and,
in y = B_z(tau) U, whose ZMP rows stay bounds on y, the first row of B_z(tau)^-1 scaled by dT / tau
(the equality rows' first column, the synthesis row's tau-lead, the split U = B_z(tau)^-1 y) and
one Hessian entry (w1 u_0^2 of eq. 36, H_y[0, 0], weighted by the first sample's share tau / dT:
build_mpc_problem says why). The references and windows are those of the grid point before t, t_g =
t + tau - dT, but the first sample's ZMP window starts at t (its past is no constraint:
`_Horizon`'s grid_bounds). On a grid point (tau = dT) the maps are restored to the old ones: the QP
of eq. 37 is the old one bit for bit (tests/test_unified_grid.py). A first sample of a few ticks
has its rate nearly free (its cost's weight tau / dT) and jolts the torques before each grid point:
the nominal walk's double-support torque chatter is 3.5 times the default's with half a tick, 1.9
times with dT / 2; one pushed walk of the study (+5 N s, 60 N m) survives with half a tick, none
with dT / 2 (README, "The unified QP on the MPC's sample grid"). So the option stays off by
default.

Conditioning. The solver sees the MPC block in ZMP coordinates y = B_z U (the predicted ZMP
samples less their free response, X_z = zmp_offset + y), an invertible change of variables
(B_z = dT x lower-triangular ones, so U = B_z^-1 y is a difference of neighbours) that leaves the
optimum unchanged: the ZMP bounds of eq. 28 become bounds on y, the equalities A_eq B_z^-1, and
H_p becomes B_z^-T H_p B_z^-1 = tridiagonal + the rank-one soft COM-goal term
2 w_goal (zeta_row B_z^-1)' (zeta_row B_z^-1) of lipm_mpc_problem.py, which is lifted into one
more variable g = zeta_row U with cost w_goal g^2 (checked at construction; the dense block is
kept if the MPC's cost ever stops having this form). The dense lower-triangular ZMP rows and the
dense Hessian are what made the interior-point factorization fill in: Clarabel takes ~1.1 ms a
solve in U, ~0.4 ms in these coordinates; a warm-started OSQP converges in tens of iterations
instead of thousands. The synthesis row is kept in the chapter's form (units of m, like the ZMP
rows); the cost blocks keep the chapter's relative weight 1. Warm starts are kept in the
solver's coordinates [u; y; delta; g] (`layout`); they serve OSQP only (Drake's Clarabel
ignores the initial guess).
"""

import bisect
import dataclasses
import functools
import math

import numpy as np

from drake_biped.control import compiled_unified
from drake_biped.control.clf_qp import (
    ClfProblem,
    ClfQp,
    ClfQpBlocks,
    ClfQpConfig,
    ClfQpSolution,
    ClfTerm,
    solver_options,
)
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.qp import ParametricQp, QpResult
from drake_biped.control.qp_layout import QpLayout
from drake_biped.control.robot_model import RobotSnapshot
from drake_biped.model_params import LEGS
from drake_biped.planning.gait import GaitSchedule
from drake_biped.planning.lipm_mpc_problem import (
    _WINDOW_EPS,
    MpcConfig,
    MpcProblem,
    MpcStructure,
    build_mpc_problem,
    grid_first_sample,
    grid_point_before,
)

SYNTHESIS_ZMP = ("next_tick", "current", "first_sample", "source")
# tau of x_z = x_z0 + tau U_0 for the "source" reading [s]: U_0 [m/s] stands in the ZMP's slot.
SOURCE_ZMP_LEAD = 1.0
# CLF outputs per contact mode with COM x removed: COM z and torso pitch, plus the swing sole's
# x, z and pitch in single support.
UNIFIED_MODES: dict[tuple[str, ...], int] = {BOTH: 2, **{(leg,): 5 for leg in LEGS}}


@dataclasses.dataclass
class UnifiedQpBlocks:
    """The unified QP of one tick: min 1/2 z'Hz + f'z, lb <= A z <= ub, A_eq z = b_eq.

    The MPC's part is updated in place (`_Horizon`); its whole problem of the tick (`mpc`,
    build_mpc_problem at t and x0) is built only when asked for."""

    H: np.ndarray
    f: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    clf: ClfQpBlocks | None  # the CLF-QP's blocks (arrays reused by the next tick)
    zmp_lead: float  # tau of x_z = x_z0 + tau U_0 [s]
    structure: MpcStructure
    schedule: GaitSchedule
    t: float = math.nan  # the MPC's t0 [s]
    x0: np.ndarray | None = None  # the MPC's initial state [x_c, xdot_c, x_z0]
    zmp_offset: np.ndarray | None = None  # the predicted ZMP's free response, X_z = it + y
    zmp_lo: np.ndarray | None = None  # the ZMP bounds of the samples (eq. 28)
    zmp_hi: np.ndarray | None = None
    first_duration: float | None = None  # tau, the first sample's [s] (on the grid); None: dT

    @property
    def mpc(self) -> MpcProblem:
        """The MPC problem of this tick (build_mpc_problem at t, x0)."""
        return build_mpc_problem(
            self.structure, self.schedule, self.t, self.x0, self.first_duration
        )


@dataclasses.dataclass
class UnifiedQpSolution:
    """A solved tick.

    Attributes:
        u: torques [N m]; U: the MPC's ZMP rates [m/s]; delta: the CLF relaxation.
        clf: the CLF part as a ClfQpSolution (wrenches, V, v_dot).
        zmp: the synthesis x_z [m], the ZMP the full model is asked to realize.
        com_accel: the full model's planned COM x acceleration [m/s^2].
        lipm_accel: omega^2 (x_c - x_z) [m/s^2] (equal to com_accel at a solution).
        next_zmp_state: the LIPM's ZMP at the next tick, x_z0 + h U_0 [m].
        capture_slack: s+ - s- of the MPC's equality rows (0 with the hard rows) [m].
        mpc: the MPC problem of this tick (its predict(U) gives the plan).
        result: the solver's result; ok: solved, finite and inside the ZMP bounds.
    """

    u: np.ndarray
    U: np.ndarray
    delta: float
    clf: ClfQpSolution
    zmp: float
    com_accel: float
    lipm_accel: float
    next_zmp_state: float
    result: QpResult
    ok: bool
    structure: MpcStructure | None = None
    schedule: GaitSchedule | None = None
    t: float = math.nan
    x0: np.ndarray | None = None
    capture_slack: np.ndarray | None = None
    first_duration: float | None = None

    @functools.cached_property
    def mpc(self) -> MpcProblem:
        """The MPC problem of this tick (built on demand: the tick needs only its arrays)."""
        return build_mpc_problem(
            self.structure, self.schedule, self.t, self.x0, self.first_duration
        )

    @property
    def V(self) -> float:
        """The output CLF's value."""
        return self.clf.V


class UnifiedQp:
    """Eq. 37 for one robot: one ParametricQp per contact mode, built once, updated every tick.

    Args:
        clf_config: the CLF-QP's gains and limits (its solver solves the unified QP).
        B: the actuation matrix (nv, nu).
        mpc_config: the LIPM-MPC's parameters (z0, dT, N, weights, terminal constraints).
        schedule: the walk (ZMP bounds and references of the MPC).
        control_period: h, the control tick [s] (the LIPM's ZMP advances by h U_0 per tick).
        synthesis_zmp: which x_z enters the synthesis equality, one of SYNTHESIS_ZMP.
        terms: further CLF terms of the embedded CLF-QP (each brings its slack column).
        torque_limits: |u| bounds per actuator [N m] (default clf_config.torque_limit).
        capture_penalty: p [1/m] of the MPC's equality rows' L1 slacks; None: hard rows
            (module docstring).
        on_grid: re-plan every tick on the MPC's sample grid, the first sample ending at the
            next grid point (module docstring, "On the sample grid"); False: samples at
            t + k dT, the MPC's grid moving with every tick.
        grid_min_first: on the grid, the shortest first sample [s]: a shorter one is merged
            with the next (tau + dT); None: half a control tick (module docstring, "On the
            sample grid").
    """

    def __init__(
        self,
        clf_config: ClfQpConfig,
        B: np.ndarray,
        mpc_config: MpcConfig,
        schedule: GaitSchedule,
        control_period: float,
        synthesis_zmp: str = "next_tick",
        terms: tuple[ClfTerm, ...] = (),
        torque_limits: np.ndarray | None = None,
        capture_penalty: float | None = None,
        on_grid: bool = False,
        grid_min_first: float | None = None,
    ):
        if not control_period > 0:
            raise ValueError(f"control_period must be positive [s], got {control_period}")
        if synthesis_zmp not in SYNTHESIS_ZMP:
            raise ValueError(
                f"synthesis_zmp must be one of {', '.join(SYNTHESIS_ZMP)}, got {synthesis_zmp!r}"
            )
        self.clf_config, self.mpc_config, self.schedule = clf_config, mpc_config, schedule
        self.control_period = control_period
        self.synthesis_zmp = synthesis_zmp
        if capture_penalty is not None and not capture_penalty > 0:
            raise ValueError(f"capture_penalty must be positive [1/m], got {capture_penalty}")
        self.capture_penalty = capture_penalty
        leads = {
            "next_tick": control_period,
            "current": 0.0,
            "first_sample": mpc_config.dt,
            "source": SOURCE_ZMP_LEAD,
        }
        self.zmp_lead = leads[synthesis_zmp]  # tau of x_z = x_z0 + tau U_0 [s]
        walk_zmp = (schedule.config.zmp_back, schedule.config.zmp_front)
        self.clf = ClfQp(clf_config, B, UNIFIED_MODES, terms, torque_limits, walk_zmp)
        self.structure = s = MpcStructure(mpc_config)
        self.nu, self.N = B.shape[1], mpc_config.horizon_steps
        self.omega2 = mpc_config.omega**2
        self._T_inv, H_y, lift_row = _zmp_coordinates(s, mpc_config.w_goal)
        self._T_inv_t = np.ascontiguousarray(self._T_inv.T)  # f_y = B_z^-T f_p each tick
        self.lifted = lift_row is not None
        # Solver columns [u; y; the CLF terms' slacks; g], g only when lifted. The CLF-QP's
        # blocks are embedded by name (`_clf_cols`: its columns in this layout).
        slacks = [(name, 1) for name in self.clf.layout.names if name != "u"]
        num_soft = 2 * s.num_eq if capture_penalty is not None else 0  # [s+; s-] per MPC row
        soft = [("soft", num_soft)] if num_soft else []
        self.layout = QpLayout(
            [("u", self.nu), ("y", self.N), *slacks, ("g", int(self.lifted)), *soft]
        )
        self.num_vars = self.layout.size
        self._clf_cols = self.clf.layout.indices_in(self.layout)
        if self.layout["y"].start != self.nu or not np.array_equal(
            self._clf_cols[: self.nu], np.arange(self.nu)
        ):
            raise RuntimeError("the compiled kernels take u first, then y: update UnifiedQp")

        self._num_clf_rows: dict[tuple[str, ...], int] = {}
        self._qps: dict[tuple[str, ...], ParametricQp] = {}
        self._arrays: dict[tuple[str, ...], UnifiedQpBlocks] = {}
        n, y = self.num_vars, self.layout["y"]
        for stance in UNIFIED_MODES:
            num_clf = self._num_clf_rows[stance] = self.clf.num_rows(stance)
            num_ineq = num_clf + self.N + num_soft  # CLF-QP, ZMP (eq. 28), soft >= 0
            num_eq = s.num_eq + int(self.lifted) + 1
            self._qps[stance] = ParametricQp(
                n,
                num_ineq,
                num_eq,
                clf_config.solver,
                "z",
                solver_options(clf_config),
                scale=clf_config.scaled_qp,
            )
            H = np.zeros((n, n))
            H[y, y] = H_y  # constant
            A = np.zeros((num_ineq, n))
            A[num_clf : num_clf + self.N, y] = np.eye(self.N)  # ZMP rows (eq. 28): bounds on y
            A_eq = np.zeros((num_eq, n))
            A_eq[: s.num_eq, y] = s.A_eq @ self._T_inv  # r = 0 or the terminal rows, constant
            if self.lifted:
                g = self.layout.index("g")
                H[g, g] = 2.0 * mpc_config.w_goal
                A_eq[s.num_eq, y], A_eq[s.num_eq, g] = lift_row, -1.0  # g = zeta_row U
            # The synthesis row's y columns: tau U_0 = tau (B_z^-1 y)_0 (its u columns vary).
            A_eq[-1, y] = self.zmp_lead * self._T_inv[0]
            f = np.zeros(n)
            lb = np.zeros(num_ineq)
            ub = np.zeros(num_ineq)
            if num_soft:  # row + s+ - s- = b, s+, s- >= 0, cost p (s+ + s-): constant
                soft, k = self.layout["soft"], s.num_eq
                A_eq[:k, soft] = np.hstack([np.eye(k), -np.eye(k)])
                A[num_clf + self.N :, soft] = np.eye(num_soft)
                ub[num_clf + self.N :] = np.inf
                f[soft] = capture_penalty
            self._arrays[stance] = UnifiedQpBlocks(
                H=H,
                f=f,
                A=A,
                lb=lb,
                ub=ub,
                A_eq=A_eq,
                b_eq=np.zeros(num_eq),
                clf=None,
                zmp_lead=self.zmp_lead,
                structure=s,
                schedule=schedule,
            )
            # The CLF-QP's rows outside its torque columns never change (slack and torque-limit
            # rows): copied once; each tick copies the torque columns.
            A[:num_clf, self._clf_cols] = self.clf._templates[stance][0]
        probe = build_mpc_problem(s, schedule, 0.0, np.zeros(3))
        if probe.A_ineq is not s.B_z:
            raise RuntimeError("build_mpc_problem's ZMP rows are no longer B_z: update UnifiedQp")
        self._horizon = _Horizon(s, schedule)
        self._gradient = _gradient_map(s, self._T_inv_t)  # f_y = K [x0; zmp goals; COM goal]
        self._gradient_input = np.zeros(self._gradient.shape[1])
        # The free responses of x0 the tick needs: the ZMP samples', lam^-N xi_N's, zeta_N's.
        self._x0_rows = np.vstack([s.A_z, s.dcm_x0, s.zeta_x0])
        self._refs = np.zeros(len(s._ref_offsets))  # x_z^goal over the horizon and the tail
        self._reference = reference_table(schedule)
        # The CLF-QP's slack columns here and there (their costs, written every tick).
        clf_slacks = [self.clf.layout.index(name) for name in self.clf.layout.names if name != "u"]
        self._slack_here = np.array([self.layout.index(name) for name, _ in slacks], dtype=int)
        self._slack_there = np.array(clf_slacks, dtype=int)
        self._soft = self.layout["soft"] if "soft" in self.layout else None
        self.on_grid = on_grid
        self.grid_min_first = 0.5 * control_period if grid_min_first is None else grid_min_first
        if on_grid and not 0.0 <= self.grid_min_first < mpc_config.dt:
            raise ValueError(f"grid_min_first must be in [0, dT) [s], got {grid_min_first}")
        self._T_split = self._T_inv  # U = T y of the tick's solution (on the grid: T(tau))
        if on_grid:
            self._grid_setup(lift_row)

    def _grid_setup(self, lift_row: np.ndarray | None) -> None:
        """The constants of the maps on the sample grid (compiled_unified.grid_maps)."""
        cfg, s, T_inv = self.mpc_config, self.structure, self._T_inv
        if cfg.cost != "eq36":
            raise ValueError(
                "on_grid needs the MPC's cost eq36 (the source cost's H is dense in y)"
            )
        if lift_row is None and cfg.w_goal > 0:
            raise ValueError("on_grid needs the MPC block's lifted form (Conditioning)")
        if np.any(T_inv[0, 1:] != 0.0):
            raise RuntimeError("B_z^-1's first row is no longer e_0 / dT: update UnifiedQp")
        c_xi, c_zeta = s.c_xi, s.c_zeta
        last_power = s.powers[-3:]  # A^{N-1}
        B_end = s.prediction.B_bar[-3:]  # x_N's rows: column j is A^{N-1-j} B
        self._grid = g = {
            "discount_rest": s.discount * s.lam,  # lam^-(N-1)
            "r_xi": c_xi @ last_power,
            "r_zeta": c_zeta @ last_power,
            "base_xi": (c_xi @ B_end)[1:] @ T_inv[1:],  # samples 2..N's part of r's y row
            "base_zeta": (c_zeta @ B_end)[1:] @ T_inv[1:],
            "first": cfg.dt * T_inv[0],
            "K_free": _gradient_map(s, self._T_inv_t, with_goal=False),
        }
        self._grid_lift = s.num_eq if self.lifted else -1
        self._grid_h00 = {stance: b.H[self.nu, self.nu] for stance, b in self._arrays.items()}
        # On a grid point (tau = dT) the old maps, bit for bit (their constant rows and H[y0, y0]
        # are the same in every mode): restored instead of recomputed to rounding.
        rows, A_eq = s.num_eq + int(self.lifted), self._arrays[BOTH].A_eq
        y = self.layout["y"]
        self._grid_old = {
            "x0_rows": self._x0_rows[-2:].copy(),
            "gradient": self._gradient.copy(),
            "eq_rows": (slice(0, rows), A_eq[:rows, y].copy()),
            "synthesis": A_eq[-1, y].copy(),
        }
        # the tick's own copies, rewritten by grid_maps (the rest of each is constant)
        self._x0_rows = self._x0_rows.copy()
        self._gradient = self._gradient.copy()
        self._T_split = T_inv.copy()
        self._min_first = self.grid_min_first
        # grid_maps' arguments after tau, per mode (the constants and the mode's kept arrays)
        head = (
            cfg.dt, cfg.omega, cfg.discretization == "euler", g["discount_rest"], g["r_xi"],
            g["r_zeta"], g["base_xi"], g["base_zeta"], g["first"], g["K_free"], cfg.w_goal, cfg.w1,
        )  # fmt: skip
        tail = (
            self.zmp_lead, cfg.terminal_constraints, self._grid_lift, T_inv, self._x0_rows,
            self._gradient, self._T_split,
        )  # fmt: skip
        self._grid_args = {
            stance: (*head, self._grid_h00[stance], *tail, b.H, b.A_eq, self.nu)
            for stance, b in self._arrays.items()
        }

    def _grid_restore(self, blocks: UnifiedQpBlocks, stance: tuple[str, ...]) -> None:
        """The maps of a grid point: the old ones (`_grid_old`), what grid_maps wrote undone."""
        old, y = self._grid_old, self.layout["y"]
        self._x0_rows[-2:] = old["x0_rows"]
        self._gradient[:] = old["gradient"]
        self._T_split[0] = self._T_inv[0]
        rows, values = old["eq_rows"]
        blocks.A_eq[rows, y] = values
        blocks.A_eq[-1, y] = old["synthesis"]
        blocks.H[self.nu, self.nu] = self._grid_h00[stance]

    def assemble(
        self, snap: RobotSnapshot, problem: ClfProblem, t: float, zmp_state: float
    ) -> UnifiedQpBlocks:
        """The coefficients of eq. 37 at time t [s], in the solver's coordinates (arrays reused
        by the next call).

        Args:
            snap: the robot's state, evaluated.
            problem: the CLF-QP's stance, outputs (without COM x) and caps.
            t: the time [s], the MPC's t0.
            zmp_state: the LIPM's ZMP x_z0 at t [m] (the MPC's own state; replaced by the COM
                for the "source" reading, `initial_zmp`).
        """
        stance = problem.stance
        blocks = self._arrays.get(stance)
        if blocks is None:
            raise ValueError(f"unknown contact mode {stance}: choose one of {list(UNIFIED_MODES)}")
        s = self.structure
        clf = self.clf.assemble(snap, problem)
        zmp_state = self.initial_zmp(snap, zmp_state)
        # The ZMP bounds change only when a sample's window crosses a phase boundary
        # (`_Horizon`); the rest, one compiled call (compiled_unified.unified_rows):
        #  - the CLF-QP's torque columns and its slacks' costs (the rest is constant);
        #  - the MPC's blocks, build_mpc_problem's numbers in the solver's coordinates: the ZMP
        #    rows' bounds zmp_lo/hi - A_z x0 on y = B_z U, the gradient, linear in x0 and the
        #    references (`_gradient_map`), and r = 0 (or the terminal rows);
        #  - synthesis (eq. 37, last row; eq. 25): the full model's COM x acceleration,
        #    J_x v_dot + Jdot_v_x = J_x V_u u + J_x V_0 + Jdot_v_x, equals omega^2 (x_c - x_z),
        #    x_z = x_z0 + tau U_0; in the chapter's units (m), divided by omega^2:
        #      (1/omega^2) J_x V_u u + tau U_0 = x_c - x_z0 - (1/omega^2)(J_x V_0 + Jdot_v_x).
        tau = t_ref = discount = None
        if self.on_grid:  # the first sample tau long, to the next grid point (On the grid)
            dt = self.mpc_config.dt
            tau = grid_first_sample(t, dt, self._min_first)
            if tau == dt:
                t_ref, discount = t, s.discount
                self._grid_restore(blocks, stance)
            else:
                t_ref = grid_point_before(t, tau, dt)  # t_g: build_mpc_problem's
                discount = compiled_unified.grid_maps(tau, *self._grid_args[stance])
            zmp_lo, zmp_hi = self._horizon.grid_bounds(t, t_ref, tau != dt)
        else:
            zmp_lo, zmp_hi = self._horizon.bounds(t)
        x0, zmp_offset = np.empty(3), np.empty(self.N)  # the tick's own (a solution keeps x0)
        J_x = np.ascontiguousarray(snap.J_com[0])  # the kernel's type whatever snap's layout
        compiled_unified.unified_rows(
            clf.H, clf.f, clf.A, clf.lb, clf.ub, self._slack_here, self._slack_there,
            snap.com[0], J_x, snap.v, snap.com_Jdot_v[0], clf.dynamics.V,
            t if t_ref is None else t_ref, zmp_state,
            self.omega2, s._ref_offsets, *self._reference, self._x0_rows, self._gradient,
            s.tail_weights, s.discount if discount is None else discount,
            self.mpc_config.terminal_constraints, zmp_lo, zmp_hi,
            blocks.H, blocks.f, blocks.A, blocks.lb, blocks.ub, blocks.A_eq, blocks.b_eq, x0,
            zmp_offset, self._refs, self._gradient_input,
        )  # fmt: skip
        blocks.clf, blocks.t, blocks.x0, blocks.first_duration = clf, t, x0, tau
        blocks.zmp_offset, blocks.zmp_lo, blocks.zmp_hi = zmp_offset, zmp_lo, zmp_hi
        return blocks

    def solve(
        self,
        snap: RobotSnapshot,
        problem: ClfProblem,
        t: float,
        zmp_state: float,
        initial_guess: np.ndarray | None = None,
    ) -> UnifiedQpSolution:
        """One tick of eq. 37 (arguments as in `assemble`; initial_guess: the last solution's
        `result.x`, in the solver's coordinates; used by OSQP only, Clarabel ignores it)."""
        blocks = self.assemble(snap, problem, t, zmp_state)
        qp = self._qps[problem.stance]
        qp.update(blocks.H, blocks.f, blocks.A, blocks.lb, blocks.ub, blocks.A_eq, blocks.b_eq)
        result = qp.solve(initial_guess)
        return self.solution(blocks, result, snap, self.initial_zmp(snap, zmp_state))

    def initial_zmp(self, snap: RobotSnapshot, zmp_state: float) -> float:
        """The MPC's initial ZMP x_z0: the LIPM's own (`zmp_state`), or the COM for "source"."""
        return float(snap.com[0]) if self.synthesis_zmp == "source" else zmp_state

    def solution(
        self, blocks: UnifiedQpBlocks, result: QpResult, snap: RobotSnapshot, zmp_state: float
    ) -> UnifiedQpSolution:
        """Splits `result` into its parts and checks it (finite, MPC's ZMP inside its bounds)."""
        x, dyn = result.x, blocks.clf.dynamics
        U = np.empty(self.N)
        # U = B_z^-1 y, the checks (x finite, the predicted ZMP X_z = zmp_offset + y inside its
        # bounds, eq. 28) and the full model's COM x acceleration, in one compiled call.
        finite, inside, com_accel = compiled_unified.unified_split(
            x, self._T_split, blocks.zmp_offset, blocks.zmp_lo, blocks.zmp_hi,
            self.mpc_config.bound_tolerance, dyn.V, np.ascontiguousarray(snap.J_com[0]),
            snap.com_Jdot_v[0], U,
        )  # fmt: skip
        clf = blocks.clf.solution(result, x[self._clf_cols])
        U_0 = float(U[0])
        zmp = zmp_state + blocks.zmp_lead * U_0
        capture_slack = np.zeros(self.structure.num_eq)
        if self._soft is not None:
            soft, k = x[self._soft], self.structure.num_eq
            capture_slack = soft[:k] - soft[k:]
        return UnifiedQpSolution(
            u=clf.u,
            U=U,
            delta=clf.delta,
            clf=clf,
            zmp=zmp,
            com_accel=com_accel,
            lipm_accel=self.omega2 * (float(snap.com[0]) - zmp),
            next_zmp_state=zmp_state + self.control_period * U_0,
            result=result,
            ok=result.ok and finite and inside,
            structure=blocks.structure,
            schedule=blocks.schedule,
            t=blocks.t,
            x0=blocks.x0,
            capture_slack=capture_slack,
            first_duration=blocks.first_duration,
        )


class _Horizon:
    """The ZMP bounds of the MPC's samples (build_mpc_problem's zmp_bounds_over), recomputed
    only when a sample's window may have crossed a phase boundary.

    Sample k's window is [t + o_k - dT + eps, t + o_k + dT - eps] (o_k = k dT); its bounds are
    those of the phases its two ends fall in. Those phases stay the same while t stays inside
    [t_from, t_until), the latest a window end entered its phase and the earliest one leaves it
    (less a margin far above rounding and far below a tick or eps): inside, the cached bounds
    are the ones zmp_bounds_over would give; outside, they are recomputed by it.
    """

    MARGIN = 1e-11  # [s]: 1000 times the rounding of t + o_k at t ~ 40 s, 100 times below eps

    def __init__(self, structure: MpcStructure, schedule: GaitSchedule):
        self._dt = dt = structure.config.dt
        self._schedule = schedule
        self._offsets = structure.step_offsets
        self._lead = structure.step_offsets - dt + _WINDOW_EPS  # window starts less t
        self._lag = structure.step_offsets + dt - _WINDOW_EPS  # window ends less t
        starts = [p.t_start for p in schedule.phases]
        self._starts = np.array(starts)
        self._ends = np.array(starts[1:] + [math.inf])
        self._starts[0] = -math.inf  # before the first phase: the first phase's bounds
        self._valid = (math.inf, -math.inf)  # [t_from, t_until): empty
        self._bounds: tuple[np.ndarray, np.ndarray] | None = None
        self._phase_starts = list(self._starts)  # for bisect (grid_bounds)
        self._first_key: tuple | None = None
        self._first_bounds: tuple[np.ndarray, np.ndarray] | None = None

    def bounds(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        t_from, t_until = self._valid
        if not t_from <= t < t_until:
            t_k = t + self._offsets  # build_mpc_problem's floats, exactly
            self._bounds = self._schedule.zmp_bounds_over(
                t_k - self._dt + _WINDOW_EPS, t_k + self._dt - _WINDOW_EPS
            )
            self._valid = self._window(t)
        return self._bounds

    def grid_bounds(self, t: float, t_ref: float, off_grid: bool) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of build_mpc_problem on the grid (first_duration tau, t_ref = t_g):
        the windows at t_g, but, off a grid point, the first sample's from t on. The two
        differ only when t + eps and t_g + eps lie in different phases; then the first
        sample's bounds are recomputed, once per phase and cached window."""
        bounds = self.bounds(t_ref)
        if not off_grid:
            return bounds
        phase = bisect.bisect_right(self._phase_starts, t + _WINDOW_EPS)
        if phase == bisect.bisect_right(self._phase_starts, t_ref + _WINDOW_EPS):
            return bounds
        key = (self._valid, phase)
        if key != self._first_key:
            t_1 = t_ref + self._offsets[:1]  # build_mpc_problem's floats
            lo_1, hi_1 = self._schedule.zmp_bounds_over(
                np.array([t + _WINDOW_EPS]), t_1 + self._dt - _WINDOW_EPS
            )
            lo, hi = bounds[0].copy(), bounds[1].copy()
            lo[0], hi[0] = lo_1[0], hi_1[0]
            self._first_key, self._first_bounds = key, (lo, hi)
        return self._first_bounds

    def _window(self, t: float) -> tuple[float, float]:
        t_from, t_until = -math.inf, math.inf
        for offsets in (self._lead, self._lag):
            ends = t + offsets
            i = np.searchsorted(self._starts, ends, side="right") - 1  # >= 0: starts[0] = -inf
            t_from = max(t_from, float(np.max(self._starts[i] - offsets)))
            t_until = min(t_until, float(np.min(self._ends[i] - offsets)))
        return t_from + self.MARGIN, t_until - self.MARGIN


def reference_table(schedule: GaitSchedule) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(starts, durations, zmp_ends) of the phases, the desired ZMP at every phase boundary
    (phase i runs from zmp_ends[i] to zmp_ends[i + 1]): GaitSchedule.desired_zmp's table, for
    compiled_unified.desired_zmp_at."""
    starts, zmp_ends = schedule.zmp_breakpoints()
    durations = np.array([p.duration for p in schedule.phases])
    return np.ascontiguousarray(starts[:-1]), durations, np.ascontiguousarray(zmp_ends)


def _gradient_map(
    structure: MpcStructure, T_inv_t: np.ndarray, with_goal: bool = True
) -> np.ndarray:
    """K with f_y = K [x0; zmp_goal (N); com_goal]: build_mpc_problem's gradient f (eq. 36 or
    the source's COM terms, and the soft COM goal unless with_goal is False) in the solver's
    coordinates, B_z^-T f."""
    cfg, s = structure.config, structure
    n = cfg.horizon_steps
    goal = 2.0 * cfg.w_goal * s.zeta_row
    if cfg.cost == "eq36":  # 2 w2 B_z'(A_z x0 - zmp_goal)
        Kx = 2.0 * cfg.w2 * (s.B_z.T @ s.A_z)
        Kg = -2.0 * cfg.w2 * s.B_z.T
        kc = np.zeros(n)
    else:  # 2 w2 B_c'(A_c x0 - com_goal) + 2 w3 B_v' A_v x0
        Kx = 2.0 * (cfg.w2 * (s.B_c.T @ s.A_c) + cfg.w3 * (s.B_v.T @ s.A_v))
        Kg = np.zeros((n, n))
        kc = -2.0 * cfg.w2 * s.B_c.T @ np.ones(n)
    if with_goal:
        Kx = Kx + np.outer(goal, s.zeta_x0)  # + 2 w_goal (zeta_x0 x0 - com_goal) zeta_row
        kc = kc - goal
    return T_inv_t @ np.column_stack([Kx, Kg, kc])


def _zmp_coordinates(
    structure: MpcStructure, w_goal: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(B_z^-1, H_y, lift_row) of the MPC block in y = B_z U (see Conditioning).

    H_y is B_z^-T (H_p - 2 w_goal zeta' zeta) B_z^-1 with the rank-one COM-goal term lifted out
    (lift_row = zeta_row B_z^-1, g = lift_row y), when what is left is tridiagonal; otherwise the
    dense B_z^-T H_p B_z^-1 and lift_row None.
    """
    T_inv = np.linalg.inv(structure.B_z)
    dense = T_inv.T @ structure.H @ T_inv
    goal = 2.0 * w_goal * np.outer(structure.zeta_row, structure.zeta_row)
    rest = T_inv.T @ (structure.H - goal) @ T_inv
    band = np.abs(np.subtract.outer(np.arange(len(rest)), np.arange(len(rest)))) <= 1
    off_band = np.abs(rest[~band])  # empty for a horizon of one or two samples
    if w_goal > 0 and np.max(off_band, initial=0.0) <= 1e-9 * np.max(np.abs(rest)):
        rest = np.where(band, rest, 0.0)
        return T_inv, 0.5 * (rest + rest.T), structure.zeta_row @ T_inv
    return T_inv, 0.5 * (dense + dense.T), None
