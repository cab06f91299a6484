"""The LIPM-MPC problem (chapter eqs. 27, 28, 36) as plain matrices, apart from any solver.

`MpcConfig` and the schedule give `MpcStructure` (what depends on the configuration only, computed
once) and, for each start time and state, `build_mpc_problem` -> `MpcProblem`: the condensed QP in
plain numpy, to be solved by `lipm_mpc.LipmMpc` or embedded as the U block of the unified QP of
eq. 37. (The split follows qpmpc's mpc_problem.py / mpc_qp.py.)

Decision variables: U = [u_0 .. u_{N-1}], the ZMP rates [m/s] over the N samples of the horizon.

Cost. Eq. 36 is w1 U'U + w2 |X_z - X_z^goal|^2. Neither term depends on the COM (the ZMP rows of
eq. 27 are a pure integrator), so with eq. 36 alone nothing stops the COM from diverging at the
rate omega; and the chapter's text asks the cost to also drive the COM to x_c^goal at t0 + N, a
term its formula lacks. In the modes of the LIPM, divergent xi = x_c + xdot_c / omega (the capture
point) and convergent zeta = x_c - xdot_c / omega, we add:

- one equality, the stability (capture-point) condition of intrinsically stable MPC (Scianca et
  al. 2020), on when the terminal equalities are off:

      r = lam^-N (xi_N - xi_tail) = 0,  xi_tail = omega int_0^inf e^{-omega s} x_z^goal(t_N + s) ds,

  the capture point that keeps the COM bounded if the ZMP follows its reference after the horizon.
  lam is the model's unstable eigenvalue (e^{omega dT}, or 1 + omega dT for Euler); the discount
  lam^-N makes the row O(1) instead of O(lam^N) ~ 3e4 at N dT = 3 s, well conditioned for every N.
  A weight cannot replace it: w_dcm r^2 needs w_dcm >~ 1e3 to hold the closed loop (eq. 36 makes
  the ZMP rate expensive: its tracking time constant is sqrt(w1 / w2) ~ 3 s), and even then the
  leftover |r| ~ 5e-4 m grows by lam^N to a predicted COM 15 m off at the end of every horizon.
- w_goal (zeta_N - x_c^goal)^2, the chapter's COM goal in soft form. With xi_N fixed by r, it
  places x_c,N = (xi_N + zeta_N) / 2 without the x_c,N row, which the unstable mode dominates.
  w_goal = 10 brings the closed-loop walk to rest within 5 mm of the final midpoint at the end of
  the schedule, against 18 mm without it.

The source's cost (`cost: source`). The chapter gives no weights. The authors' COM_replan.m,
whose w1 = 1, w2 = 0.1, w3 = 0.1 are the defaults here, has no ZMP-tracking term: it weights the
ZMP rate, every predicted COM position against one goal (desireX, the COM goal of the step) and
every predicted COM velocity against desireV, with terminal equalities on both. `cost: source`
replaces eq. 36's ZMP term by w2 |X_c - x_c^goal|^2 + w3 |Xdot_c|^2 with x_c^goal as below and
the velocity goal 0 (COM_plan.m overwrites desireV with 0; COM_replan.m's drifts with the phase
in the stance-foot frame); r = 0 (or the terminal equalities) and the w_goal term stay.

Terminal constraints (optional, `terminal_constraints`, then they replace r = 0): x_c,N = x_c^goal
and xdot_c,N = 0 with x_c^goal the desired ZMP at t_N, the end of the horizon. The source's
COM_plan.m plans one step from double support to a goal one step ahead with terminal velocity 0
(its `desireV` is set and then overwritten with 0); COM_replan.m uses a goal and velocity that drift
with the phase time in the stance-foot frame. Taking the goal from the schedule's desired ZMP is
COM_plan.m's choice for any t0: the COM comes to rest above the planned ZMP at the end of every
horizon (a capturable plan), and at the end of the walk that is the final midpoint. They are
imposed as their modes, lam^-N (xi_N - x_c^goal) = 0 and zeta_N = x_c^goal: the raw x_c,N and
xdot_c,N rows are nearly parallel (both follow the unstable mode; norms ~2e3 and ~8e3), which
stalls OSQP at its iteration limit; these have norms ~0.1 and ~0.5. On their feasible set the
w_goal term is constant, so with them on the cost is eq. 36 exactly.

ZMP bounds (eq. 28): the ZMP is linear between samples (zero-order-hold input), so sample k is
kept inside the intersection of the supports over (t_k - dT, t_k + dT); then the ZMP lies inside
the support at every instant, even when phase changes fall between samples. The three domains
N1, N2, N3 of the chapter fall out of sampling the gait schedule at t0 + k dT.

On the sample grid (`build_mpc_problem`'s first_duration tau, for the unified QP re-planned
every control tick): the first sample ends at the next grid point, t_1 = t0 + tau, and the
horizon's maps differ from eq. 27's only through the first transition A(tau), B(tau)
(`MpcStructure.first_sample`); the separate planner, which re-plans on the grid itself, never
asks for it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from drake_biped.control.qp import QP_SOLVERS
from drake_biped.planning.gait import GaitSchedule
from drake_biped.planning.lipm import (
    DISCRETIZATIONS,
    discrete_lipm,
    lipm_omega,
    lipm_prediction,
)

MPC_COSTS = ("eq36", "source")
# Tail of the DCM integral: sampled until e^{-omega s} < 1e-6, then the last value is held.
_TAIL_DECAY = 14.0
# Phase changes closer than this to the edge of a sample's window do not count [s].
_WINDOW_EPS = 1e-9
# A time this close to a sample-grid point k dT is on it [s] (grid_first_sample).
_GRID_EPS = 1e-9


MAX_HORIZON_STEPS = 1000  # N beyond this: the condensed QP's dense matrices exhaust memory


@dataclasses.dataclass(frozen=True)
class MpcConfig:
    """The LIPM-MPC parameters (defaults: the chapter's Table 1 and the MATLAB source)."""

    com_height: float  # z0, the LIPM's constant COM height [m] (from the caller's robot)
    dt: float = 0.1  # MPC sampling time dT [s] (Table 1)
    horizon_steps: int = 30  # N: a 3 s horizon at dT = 0.1 s (Table 1)
    w1: float = 1.0  # weight on U'U [1/(m/s)^2] (COM_replan.m's w1; the chapter gives none)
    # eq36: w2 |X_z - X_z^goal|^2, the chapter's ZMP tracking. source: COM_replan.m's cost,
    # w2 |X_c - x_c^goal|^2 + w3 |Xdot_c|^2 on the predicted COM (module docstring).
    cost: str = "eq36"
    w2: float = 0.1  # eq36: on the ZMP [1/m^2]; source: on the COM position (COM_replan.m w2)
    w3: float = 0.1  # source only: on the COM velocity [1/(m/s)^2] (COM_replan.m w3)
    w_goal: float = 10.0  # weight on (zeta_N - x_c^goal)^2, the soft COM goal [1/m^2] (module doc)
    terminal_constraints: bool = False  # x_c,N = x_c^goal, xdot_c,N = 0 (COM_plan.m), not r = 0
    g: float = 9.81  # gravity [m/s^2]
    discretization: str = "exact"  # "exact" (zero-order hold) or "euler" (eq. 26)
    solver: str = "clarabel"  # "clarabel" or "osqp"
    bound_tolerance: float = 1e-6  # accepted ZMP bound violation of a solution [m]
    terminal_tolerance: float = 1e-6  # accepted terminal residual [m], [m/s]
    capture_tolerance: float = 1e-3  # accepted terminal capture point outside the region [m]

    def __post_init__(self):
        if not (self.com_height > 0.0 and math.isfinite(self.com_height)):
            raise ValueError(f"MpcConfig.com_height must be positive [m], got {self.com_height}")
        if not (self.g > 0.0 and math.isfinite(self.g)):
            raise ValueError(f"MpcConfig.g must be positive [m/s^2], got {self.g}")
        if not (self.dt > 0.0 and math.isfinite(self.dt)):
            raise ValueError(f"MpcConfig.dt must be a positive sampling time [s], got {self.dt}")
        if isinstance(self.horizon_steps, bool) or not isinstance(self.horizon_steps, int):
            raise ValueError(f"MpcConfig.horizon_steps must be an int, got {self.horizon_steps!r}")
        if self.horizon_steps < 2:
            raise ValueError(f"MpcConfig.horizon_steps must be >= 2, got {self.horizon_steps}")
        if self.horizon_steps > MAX_HORIZON_STEPS:  # its matrices are dense in N
            raise ValueError(
                f"MpcConfig.horizon_steps must be <= {MAX_HORIZON_STEPS}, got {self.horizon_steps}"
            )
        if self.cost not in MPC_COSTS:
            raise ValueError(f"MpcConfig.cost must be one of {MPC_COSTS}, got {self.cost!r}")
        for name in ("w1", "w2", "w3", "w_goal"):
            value = getattr(self, name)
            if not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"MpcConfig.{name} must be a finite weight >= 0, got {value}")
        if self.w1 <= 0.0:
            raise ValueError(
                "MpcConfig.w1 must be > 0: it keeps the QP's Hessian positive definite"
            )
        if self.discretization not in DISCRETIZATIONS:
            raise ValueError(
                f"MpcConfig.discretization must be one of {DISCRETIZATIONS}, "
                f"got {self.discretization!r}"
            )
        if self.solver not in QP_SOLVERS:
            raise ValueError(f"MpcConfig.solver must be one of {QP_SOLVERS}, got {self.solver!r}")
        for name in ("bound_tolerance", "terminal_tolerance", "capture_tolerance"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"MpcConfig.{name} must be positive, got {getattr(self, name)}")

    @property
    def omega(self) -> float:
        """sqrt(g / z0) [1/s]."""
        return lipm_omega(self.com_height, self.g)

    @property
    def horizon(self) -> float:
        """N dT [s]."""
        return self.horizon_steps * self.dt


class MpcStructure:
    """The parts of the MPC problem that depend on the configuration only, computed once.

    Attributes:
        prediction: the condensed LIPM prediction (eq. 27).
        H: the Hessian of the cost in the 1/2 U'HU convention (constant).
        c_xi, c_zeta: the rows of xi = x_c + xdot_c / omega and zeta = x_c - xdot_c / omega.
        dcm_row, dcm_x0: lam^-N xi_N = dcm_row U + dcm_x0 x0 (discount = lam^-N).
        zeta_row, zeta_x0: zeta_N = zeta_row U + zeta_x0 x0.
        tail_offsets, tail_weights: xi_tail = tail_weights . x_z^goal(t_N + tail_offsets).
        A_eq: the equality rows, [dcm_row] or, with the terminal constraints, [dcm_row; zeta_row].
    """

    def __init__(self, config: MpcConfig):
        self.config = config
        n, dt, omega = config.horizon_steps, config.dt, config.omega
        self.prediction = p = lipm_prediction(omega, dt, n, config.discretization)
        self.A_c, self.B_c = p.rows(0)
        self.A_v, self.B_v = p.rows(1)
        self.A_z, self.B_z = p.rows(2)
        # The model's own unstable eigenvalue (e^{omega dT} exact, 1 + omega dT Euler), eigenvector
        # [1, omega]: xi_N grows as lam^N, so lam^-N makes its row O(1).
        self.lam = lam = p.A_d[0, 0] + p.A_d[0, 1] * omega
        self.discount = lam ** (-n)
        # P = [I; A; ..; A^{N-1}] (3N, 3): x_{k+1} = A^k x_1 + .. (first_sample)
        self.powers = np.vstack([np.eye(3), p.A_bar[:-3]])
        self.c_xi = np.array([1.0, 1.0 / omega, 0.0])
        self.c_zeta = np.array([1.0, -1.0 / omega, 0.0])
        self.tail_offsets, self.tail_weights = _dcm_tail_weights(omega, dt)
        (self.dcm_x0, self.dcm_row, self.zeta_x0, self.zeta_row, self.H, self.A_eq) = (
            self.cost_rows(p.A_bar, p.B_bar, self.discount, np.ones(n))
        )
        self.num_eq = self.A_eq.shape[0]
        self.step_offsets = dt * np.arange(1, n + 1)  # t_k - t0, k = 1..N
        # Reference samples for the horizon and the tail in one vectorized schedule call.
        self._ref_offsets = np.concatenate([self.step_offsets, n * dt + self.tail_offsets])

    def cost_rows(self, A_bar, B_bar, discount: float, rate: np.ndarray) -> tuple:
        """(dcm_x0, dcm_row, zeta_x0, zeta_row, H, A_eq) of the prediction (A_bar, B_bar) of
        eq. 27 (`prediction`'s, or `first_sample`'s): lam^-N xi_N = dcm_row U + dcm_x0 x0 with
        `discount` for lam^-N, zeta_N = zeta_row U + zeta_x0 x0, the Hessian of eq. 36 (or the
        source cost) plus the COM-goal term with the rate's cost w1 sum_k rate_k u_k^2, and
        the equality rows (the Attributes)."""
        cfg = self.config
        dcm_x0, dcm_row = discount * (self.c_xi @ A_bar[-3:]), discount * (self.c_xi @ B_bar[-3:])
        zeta_x0, zeta_row = self.c_zeta @ A_bar[-3:], self.c_zeta @ B_bar[-3:]
        B_c, B_v, B_z = B_bar[0::3], B_bar[1::3], B_bar[2::3]
        if cfg.cost == "eq36":
            tracking = cfg.w2 * B_z.T @ B_z
        else:  # COM_replan.m: the COM position and velocity over the horizon
            tracking = cfg.w2 * B_c.T @ B_c + cfg.w3 * B_v.T @ B_v
        H = 2.0 * (cfg.w1 * np.diag(rate) + tracking + cfg.w_goal * np.outer(zeta_row, zeta_row))
        A_eq = np.vstack([dcm_row, zeta_row]) if cfg.terminal_constraints else dcm_row[None, :]
        return dcm_x0, dcm_row, zeta_x0, zeta_row, H, A_eq

    def first_sample(self, tau: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(A_bar, B_bar, discount) of eq. 27 with the first sample tau [s] long, the rest dT.

        x_1 = A(tau) x0 + B(tau) u_0 (A(tau), B(tau): the LIPM's transition over tau, eq. 26
        or its zero-order hold), then x_{k+1} = A^k x_1 + sum_{1<=j<=k} A^{k-j} B u_j as before:
        A_bar(tau) = P A(tau), B_bar(tau)'s first column P B(tau), its others B_bar's
        (P = `powers`); the discount of r becomes 1 / (lam^{N-1} lam(tau)). At tau = dT these
        are A_bar, B_bar and lam^-N (to rounding).
        """
        cfg, p = self.config, self.prediction
        A1, B1 = discrete_lipm(cfg.omega, tau, cfg.discretization)
        B_bar = p.B_bar.copy()
        B_bar[:, 0] = self.powers @ B1
        lam_tau = A1[0, 0] + A1[0, 1] * cfg.omega
        return self.powers @ A1, B_bar, self.discount * self.lam / lam_tau


def grid_point_before(t: float, tau: float, dt: float) -> float:
    """t_g = t + tau - dT, the grid point before t of the MPC planned at t with its first sample
    tau long (t itself on a grid point, tau = dT: exact)."""
    return t if tau == dt else t + (tau - dt)


def grid_first_sample(t: float, dt: float, min_first: float = 0.0) -> float:
    """tau [s], the first sample's duration of the MPC planned at t on its sample grid k dT:
    up to the next grid point (dT on a grid point, within _GRID_EPS), one dT more when that
    is under min_first away (the caller's half tick: no sample shorter than it)."""
    if abs(t - round(t / dt) * dt) <= _GRID_EPS:
        return dt
    tau = (math.floor(t / dt) + 1) * dt - t
    return tau + dt if tau < min_first else tau


def _dcm_tail_weights(omega: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Weights w_j with omega int_0^inf e^{-omega s} z(s) ds = sum_j w_j z(j dt).

    Exact for z linear between the samples j dt, j = 0..M, and constant after the last one.
    """
    m = int(math.ceil(_TAIL_DECAY / (omega * dt)))
    decay = math.exp(-omega * dt)
    phi = (1.0 - decay * (1.0 + omega * dt)) / (omega * dt)  # share of the segment's end value
    start = np.exp(-omega * dt * np.arange(m))  # e^{-omega s_j}, j = 0..M-1
    weights = np.zeros(m + 1)
    weights[:m] += start * (1.0 - decay - phi)
    weights[1:] += start * phi
    weights[m] += math.exp(-omega * dt * m)
    return dt * np.arange(m + 1), weights


class CaptureRegion:
    """The capture points from which the rest of the walk can bring the LIPM to rest.

    With the ZMP anywhere inside the support at every instant (its rate is free), the capture
    point xi = x_c + xdot_c / omega obeys xidot = omega (xi - x_z). Standing at the end, the set is
    the final support; backwards through each phase of support [lo, hi], an interval [a, b] at
    the phase's end becomes [lo + (a - lo) e, hi + (b - hi) e], e = e^{-omega (t_end - t)}, at t.
    A plan whose terminal capture point leaves this set lets the COM fall whatever the ZMP does.

    Args:
        schedule: the walk.
        omega: sqrt(g / z0) [1/s].
    """

    def __init__(self, schedule: GaitSchedule, omega: float):
        self.schedule, self.omega = schedule, omega
        phases = schedule.phases
        ends = np.empty((len(phases), 2))  # the interval at each phase's end
        a, b = schedule.zmp_bounds(phases[-1].t_start)
        ends[-1] = a, b
        for i in range(len(phases) - 1, 0, -1):
            lo, hi = schedule.zmp_bounds(phases[i].t_start)
            e = math.exp(-omega * phases[i].duration)
            a, b = lo + (a - lo) * e, hi + (b - hi) * e
            ends[i - 1] = a, b
        self._ends = ends

    def __call__(self, t: float) -> tuple[float, float]:
        """(lo, hi) of the capture region at time t [s]."""
        phase = self.schedule.phase(t)
        lo, hi = self.schedule.zmp_bounds(t)
        if phase.index == len(self.schedule.phases) - 1:
            return lo, hi
        a, b = self._ends[phase.index]
        e = math.exp(-self.omega * max(phase.t_end - t, 0.0))
        return lo + (a - lo) * e, hi + (b - hi) * e


@dataclasses.dataclass
class MpcProblem:
    """The condensed QP of one plan: min 1/2 U'HU + f'U, lb <= A_ineq U <= ub, A_eq U = b_eq.

    Plain matrices, to be solved alone or embedded in the unified QP (eq. 37) as its U block.
    The predicted COM position, velocity and ZMP at t_1 .. t_N are `com_rows @ U + com_offset`,
    `vel_rows @ U + vel_offset` and `zmp_rows @ U + zmp_offset` (eq. 27).

    Attributes:
        t0: the start time [s]; times: t_0 .. t_N [s], (N+1,); x0: [x_c, xdot_c, x_z] at t0.
        H (N, N), f (N,): the cost, eq. 36 plus the COM-goal term, in the 1/2 U'HU + f'U
            convention of eq. 37.
        A_ineq (N, N), lb, ub (N,): the ZMP bounds on X_z as two-sided rows (eq. 28).
        A_eq (n_eq, N), b_eq (n_eq,): r = 0 (n_eq = 1), or the terminal equalities (n_eq = 2).
        zmp_lo, zmp_hi (N,): the ZMP bounds at t_1 .. t_N [m]; zmp_goal (N,): X_z^goal [m].
        com_goal: x_c^goal, the desired ZMP at t_N [m]; xi_tail: the reference's DCM at t_N [m].
    """

    t0: float
    times: np.ndarray
    x0: np.ndarray
    H: np.ndarray
    f: np.ndarray
    A_ineq: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    zmp_lo: np.ndarray
    zmp_hi: np.ndarray
    zmp_goal: np.ndarray
    com_goal: float
    xi_tail: float
    com_rows: np.ndarray
    com_offset: np.ndarray
    vel_rows: np.ndarray
    vel_offset: np.ndarray
    zmp_rows: np.ndarray
    zmp_offset: np.ndarray
    dcm_row: np.ndarray
    dcm_offset: float

    @property
    def num_vars(self) -> int:
        return self.H.shape[0]

    def predict(self, U: np.ndarray) -> np.ndarray:
        """The predicted states x_0 .. x_N, (N+1, 3)."""
        X = np.empty((len(U) + 1, 3))
        X[0] = self.x0
        X[1:, 0] = self.com_rows @ U + self.com_offset
        X[1:, 1] = self.vel_rows @ U + self.vel_offset
        X[1:, 2] = self.zmp_rows @ U + self.zmp_offset
        return X

    def dcm_residual(self, U: np.ndarray) -> float:
        """r, the discounted terminal DCM residual [m] (see the module docstring)."""
        return float(self.dcm_row @ U + self.dcm_offset)


def build_mpc_problem(
    structure: MpcStructure,
    schedule: GaitSchedule,
    t0: float,
    x0: np.ndarray,
    first_duration: float | None = None,
) -> MpcProblem:
    """The condensed MPC problem from state x0 = [x_c, xdot_c, x_z] at t0 [s].

    Cost eq. 36 (plus the COM-goal term, module docstring), ZMP inequalities eq. 28 over the N1,
    N2, N3 domains of the schedule, r = 0 or the terminal equalities, prediction rows eq. 27.

    first_duration: None, the samples at t0 + k dT (the separate planner's problem); or tau
    [s], the problem on the sample grid: the first sample ends at t_1 = t0 + tau, the others
    follow dT apart (t_k = t_g + k dT, t_g = t0 + tau - dT), its prediction through A(tau),
    B(tau) (MpcStructure.first_sample), its rate's cost w1 u_0^2 weighted by its share of a
    sample, tau / dT (eq. 36's w1 U'U is a sum over samples dT long: re-planned within a
    sample, the grid's plan's cost of what is left of it; unweighted, a first sample of a few
    ticks prices the ZMP's move over it ~dT / tau times more and the LIPM's ZMP stalls before
    every grid point: the nominal walk fell at 3.5 s), the references at t_k as at t_g, and
    the first sample's ZMP window starting at t0, not at t_1 - dT (in the past, or ahead of t0
    for tau > dT) (`grid_first_sample` gives tau; at tau = dT the problem is the one at t0, to
    rounding).
    """
    cfg, s = structure.config, structure
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (3,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be a finite [x_c, xdot_c, x_z], got {x0!r}")
    n = cfg.horizon_steps
    if first_duration is None:
        t_ref, t_first = t0, None
        A_c, B_c, A_v, B_v, A_z, B_z = s.A_c, s.B_c, s.A_v, s.B_v, s.A_z, s.B_z
        dcm_x0, dcm_row, zeta_x0, zeta_row = s.dcm_x0, s.dcm_row, s.zeta_x0, s.zeta_row
        discount, H, A_eq = s.discount, s.H, s.A_eq
    else:
        tau = float(first_duration)
        if not 0.0 < tau < 2.0 * cfg.dt:
            raise ValueError(f"first_duration must be in (0, 2 dT) [s], got {first_duration}")
        t_ref = grid_point_before(t0, tau, cfg.dt)
        t_first = t0 + _WINDOW_EPS if tau != cfg.dt else None
        A_bar, B_bar, discount = s.first_sample(tau)
        A_c, B_c, A_v, B_v = A_bar[0::3], B_bar[0::3], A_bar[1::3], B_bar[1::3]
        A_z, B_z = A_bar[2::3], B_bar[2::3]
        rate = np.ones(n)  # eq. 36's w1 U'U per sample dT long: the first's share tau / dT
        rate[0] = tau / cfg.dt
        dcm_x0, dcm_row, zeta_x0, zeta_row, H, A_eq = s.cost_rows(A_bar, B_bar, discount, rate)
    t_k = t_ref + s.step_offsets
    window_start = t_k - cfg.dt + _WINDOW_EPS
    if t_first is not None:  # the ZMP's path before t0 is the past: not constrained
        window_start[0] = t_first
    zmp_lo, zmp_hi = schedule.zmp_bounds_over(window_start, t_k + cfg.dt - _WINDOW_EPS)
    refs = schedule.desired_zmp(t_ref + s._ref_offsets)
    zmp_goal = refs[:n]
    com_goal = float(zmp_goal[-1])
    xi_tail = float(s.tail_weights @ refs[n:])

    zmp_offset = A_z @ x0
    com_offset = A_c @ x0
    vel_offset = A_v @ x0
    dcm_offset = float(dcm_x0 @ x0 - discount * xi_tail)
    zeta_offset = float(zeta_x0 @ x0)
    if cfg.cost == "eq36":
        tracking = cfg.w2 * (B_z.T @ (zmp_offset - zmp_goal))
    else:  # COM_replan.m: every predicted COM to the goal, every velocity to 0
        tracking = cfg.w2 * (B_c.T @ (com_offset - com_goal)) + cfg.w3 * (B_v.T @ vel_offset)
    f = 2.0 * (tracking + cfg.w_goal * (zeta_offset - com_goal) * zeta_row)
    if cfg.terminal_constraints:
        b_eq = np.array([discount * com_goal - dcm_x0 @ x0, com_goal - zeta_offset])
    else:
        b_eq = np.array([-dcm_offset])
    return MpcProblem(
        t0=float(t0),
        times=np.concatenate([[t0], t_k]),
        x0=x0,
        H=H,
        f=f,
        A_ineq=B_z,
        lb=zmp_lo - zmp_offset,
        ub=zmp_hi - zmp_offset,
        A_eq=A_eq,
        b_eq=b_eq,
        zmp_lo=zmp_lo,
        zmp_hi=zmp_hi,
        zmp_goal=zmp_goal,
        com_goal=com_goal,
        xi_tail=xi_tail,
        com_rows=B_c,
        com_offset=com_offset,
        vel_rows=B_v,
        vel_offset=vel_offset,
        zmp_rows=B_z,
        zmp_offset=zmp_offset,
        dcm_row=dcm_row,
        dcm_offset=dcm_offset,
    )
