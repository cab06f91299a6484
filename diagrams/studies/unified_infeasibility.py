"""Which of eq. 37's constraints conflict when the unified QP fails after a push (issue F).

    nice -n 10 .venv/bin/python diagrams/studies/unified_infeasibility.py [CASE ...]

Runs zmp_push_limits.py's unified cases (the shipped diagrams/unified_qp.yaml pushed with 5 N s
at 0.2 of step 1's single support, forward and backward, at 30 and 60 N m) and keeps a copy of
every failed tick's QP (UnifiedQp.solution wrapped for the run, read only). Each kept QP is then
re-solved (Clarabel, as the controller) with its rows in groups:

    clf        the CLF row and delta >= 0 (always satisfiable by delta; kept for completeness)
    torque     |u| <= the torque limit
    fz_cap     Fz <= F_max of each sole (only finite while a contact switches)
    normal     Fz >= F_min of each sole
    friction   |Fx| <= mu Fz
    sole_zmp   the CLF-QP's ZMP rows of each sole (eq. 21)
    mpc_zmp1   the MPC's ZMP bound on its first sample (eq. 28)
    mpc_zmp    the MPC's ZMP bounds on samples 2..N
    mpc_eq     the MPC's equality rows: r = 0 (the capture-point condition) or the terminal ones
    synthesis  eq. 37's synthesis equality (the full model's COM x acceleration = the LIPM's)

(the lifted variable's definition g = zeta_row U is kept always: it only names a quantity).
Per tick: which single group's removal makes the QP feasible, and a minimal conflicting set of
groups by a deletion filter (drop a group for good when the rest stays infeasible; what is left
is infeasible and becomes feasible without any one of its groups, an IIS over groups). Then the
MPC block alone: the reachable range of its capture-point residual r under the ZMP bounds (two
LPs): r = 0 outside that range means the MPC has no feasible plan whatever the torques. And the
MPC's closed loop on the LIPM alone from the robot's state at the push's end: re-planned every
1, 10, 50 or 100 ticks, and every tick on the sample grid (`aligned_plan`).

Prints one table per case (counts over the failed ticks) and the first failed tick's numbers.

    nice -n 10 .venv/bin/python diagrams/studies/unified_infeasibility.py --walks [--output DIR]

The priced rows (`capture_penalty`, diagrams/studies/unified_qp_capture_penalty.yaml) against the
hard ones on the same walks: the nominal 10-step walk, and the pushed cases on the 4-step walk
(faults.py's `shortened`: 20 s). Rows go to DIR/rows.jsonl (default
results/studies/unified_infeasibility; a re-run skips the rows there) and a table is printed:
survived, steps, distance, ZMP excursion, QP failures, and the ticks whose capture-point row
needed its slack (with the largest |s+ - s-|, undiscounted: the plan's terminal capture point's
miss). `--variants hard grid` runs the hard rows alone and re-planned on the MPC's sample grid
(task.mpc_on_grid, diagrams/studies/unified_qp_grid.yaml), the fix the LIPM-alone runs point to
(`aligned_plan`), `grid_half_dt` with first samples of dT / 2 or longer; `priced` is the
capture penalty's.

    nice -n 10 .venv/bin/python diagrams/studies/unified_infeasibility.py --multipliers

The price capture_penalty must beat: the multiplier of r = 0 (Clarabel's dual) on the hard
nominal walk (diagrams/unified_qp.yaml), every 50th tick's QP over its first 12 s (4 steps).
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

from drake_biped.bench.qp_backends import RecordedQp

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import zmp_push_limits as zpl  # noqa: E402  (the push cases and their scenarios)

CASES = ("uni_f5", "uni_b5", "uni_f5_tau60", "uni_b5_tau60")
SOFT = ROOT / "diagrams" / "studies" / "unified_qp_capture_penalty.yaml"
OUTPUT = ROOT / "results" / "studies" / "unified_infeasibility"
WALK_STEPS = 4  # the pushed walks' steps (faults.py's default)


@dataclasses.dataclass
class KeptQp:
    """One failed tick's QP, copied (a RecordedQp: min 1/2 z'Hz + f'z, lb <= A z <= ub,
    A_eq z = b_eq), with its row groups and the MPC's state."""

    t: float
    status: str
    qp: RecordedQp
    ineq_groups: dict[str, np.ndarray]
    eq_groups: dict[str, np.ndarray]
    always_eq: np.ndarray  # the lifted variable's definition
    x0: np.ndarray  # the MPC's [x_c, xdot_c, x_z0]
    zmp_lo: np.ndarray
    zmp_hi: np.ndarray
    y: slice  # the MPC's columns


def recorded(blocks) -> RecordedQp:
    """A copy of the unified QP of one tick (UnifiedQpBlocks: its arrays are the next tick's)."""
    arrays = (blocks.H, blocks.f, blocks.A, blocks.lb, blocks.ub, blocks.A_eq, blocks.b_eq)
    return RecordedQp(*(np.array(a, copy=True) for a in arrays))


def row_groups(qp, stance) -> tuple[dict, dict, np.ndarray]:
    """The named row groups of `qp` (a UnifiedQp) in `stance` (see the module docstring)."""
    rows = qp.clf.row_layout(stance)
    m = qp.clf.num_rows(stance)
    ineq: dict[str, list[int]] = collections.defaultdict(list)
    for name in rows.names:
        idx = list(range(rows[name].start, rows[name].stop))
        if name.startswith("clf_") or name.endswith("_nonnegative"):
            ineq["clf"] += idx
        elif name == "torque":
            ineq["torque"] += idx
        elif name == "wrench":
            per = ("fz_cap", "normal", "friction", "friction", "sole_zmp", "sole_zmp")
            for k, i in enumerate(idx):
                ineq[per[k % len(per)]].append(i)
        else:
            raise ValueError(f"unknown row block {name!r}: update row_groups")
    ineq["mpc_zmp1"] = [m]
    ineq["mpc_zmp"] = list(range(m + 1, m + qp.N))
    s = qp.structure
    eq = {"mpc_eq": np.arange(s.num_eq), "synthesis": np.array([s.num_eq + int(qp.lifted)])}
    always = np.arange(s.num_eq, s.num_eq + int(qp.lifted))
    return {k: np.array(v, dtype=int) for k, v in ineq.items()}, eq, always


@contextlib.contextmanager
def keep_failed_qps(limit: int):
    """Copies of the unified QP's failed ticks (at most `limit`), [KeptQp], and every tick's
    [t, x_c, xdot_c, x_z0, synthesis x_z, ok] (the MPC's state and the ZMP the full model is
    asked to realize) in the list's attribute-free companion, yielded as (kept, ticks)."""
    from drake_biped.control.unified_qp import UnifiedQp

    kept, ticks, solution = [], [], UnifiedQp.solution

    def recording(self, blocks, result, snap, zmp_state):
        sol = solution(self, blocks, result, snap, zmp_state)
        ticks.append((blocks.t, *blocks.x0, sol.zmp, float(sol.ok)))
        if not sol.ok and len(kept) < limit:
            ineq, eq, always = row_groups(self, blocks.clf.stance)
            kept.append(
                KeptQp(
                    blocks.t,
                    result.status if not result.ok else "ZMP bound check",
                    recorded(blocks),
                    ineq,
                    eq,
                    always,
                    np.array(blocks.x0, copy=True),
                    np.array(blocks.zmp_lo, copy=True),
                    np.array(blocks.zmp_hi, copy=True),
                    self.layout["y"],
                )
            )
        return sol

    UnifiedQp.solution = recording
    try:
        yield kept, ticks
    finally:
        UnifiedQp.solution = solution


def solve(kept: KeptQp, drop: set[str], linear: np.ndarray | None = None, extra_eq=None):
    """Re-solves `kept` without the row groups `drop` (Clarabel, the controller's options);
    with `linear`, minimizes linear'z instead (an LP over the same rows). Returns the
    MathematicalProgramResult."""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    qp = kept.qp
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(len(qp.f), "z")
    if linear is None:
        prog.AddQuadraticCost(qp.H, qp.f, z, is_convex=True)
    else:
        prog.AddLinearCost(linear, 0.0, z)
    keep = np.concatenate(
        [v for k, v in kept.ineq_groups.items() if k not in drop] + [np.zeros(0, dtype=int)]
    )
    lb, ub = qp.lb[keep], qp.ub[keep]
    finite = np.isfinite(lb) | np.isfinite(ub)
    if np.any(finite):
        prog.AddLinearConstraint(qp.A[keep][finite], lb[finite], ub[finite], z)
    eq = [kept.always_eq] + [v for k, v in kept.eq_groups.items() if k not in drop]
    eq = np.concatenate(eq)
    if len(eq):
        prog.AddLinearEqualityConstraint(qp.A_eq[eq], qp.b_eq[eq], z)
    if extra_eq is not None:
        prog.AddLinearEqualityConstraint(*extra_eq, z)
    return ClarabelSolver().Solve(prog)


def status(kept: KeptQp, drop: set[str]) -> str:
    """ "feasible", "infeasible" (Clarabel's certificate) or "unclear" (any other outcome,
    e.g. InsufficientProgress)."""
    from pydrake.solvers import SolutionResult

    result = solve(kept, drop)
    if result.is_success():
        return "feasible"
    infeasible = result.get_solution_result() == SolutionResult.kInfeasibleConstraints
    return "infeasible" if infeasible else "unclear"


def feasible(kept: KeptQp, drop: set[str]) -> bool:
    """Not certified infeasible (an unclear solve counts as feasible: the filter then keeps the
    group it tried, so a minimal set is never claimed from an unclear solve)."""
    return status(kept, drop) != "infeasible"


def groups_of(kept: KeptQp) -> list[str]:
    return [k for k, v in kept.ineq_groups.items() if len(v)] + list(kept.eq_groups)


def deletion_filter(kept: KeptQp) -> list[str]:
    """A minimal infeasible set of groups (each of them needed for the conflict)."""
    dropped: set[str] = set()
    for g in groups_of(kept):
        if not feasible(kept, dropped | {g}):
            dropped.add(g)
    return [g for g in groups_of(kept) if g not in dropped]


def mpc_alone(kept: KeptQp) -> tuple[float, float]:
    """The reachable range [m] of the MPC's equality row 0 (r, the discounted capture-point
    residual, less its target) under the MPC's ZMP bounds alone: min and max of A_eq[0] z - b_eq[0]
    over the ZMP rows (r = 0 needs 0 inside)."""
    mpc_only = {k for k in groups_of(kept) if k not in ("mpc_zmp1", "mpc_zmp")}
    row, target = kept.qp.A_eq[0], kept.qp.b_eq[0]
    out = []
    for sign in (1.0, -1.0):
        res = solve(kept, mpc_only, linear=sign * row)
        if not res.is_success():
            return math.nan, math.nan
        out.append(float(row @ res.GetSolution() - target))
    return min(out), max(out)


def analyse(name: str, limit: int, grid: bool = False) -> dict:
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_biped.analysis.push_compare import MIN_STEP_TIME
    from drake_biped.diagram import build_diagram
    from drake_biped.run import PushRules, RunMonitor

    case = zpl.CASES[name]
    scenario = zpl.scenario_of(case)
    if grid:  # the MPC block re-planned on its sample grid (task.mpc_on_grid)
        task = dataclasses.replace(scenario.task, mpc_on_grid=True)
        scenario = dataclasses.replace(scenario, task=task)
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    built.set_initial_state(simulator.get_mutable_context())
    rules = PushRules(
        step=1, touchdowns=1, min_step_time=MIN_STEP_TIME, fall_torso_angle=zpl.FALL_TORSO
    )
    monitor = RunMonitor(built, zpl.END, progress=False, push=rules)
    simulator.set_monitor(monitor)
    with keep_failed_qps(limit) as (kept, ticks):
        simulator.Initialize()
        simulator.AdvanceTo(zpl.END)
    qp = built.controller.task.qp
    single, iis, statuses = collections.Counter(), collections.Counter(), collections.Counter()
    ranges = []
    for k in kept:
        statuses[k.status] += 1
        for g in groups_of(k):
            single[g, status(k, {g})] += 1
        iis[" + ".join(deletion_filter(k))] += 1
        ranges.append(mpc_alone(k))
    return dict(
        name=name,
        case=case,
        kept=kept,
        single=single,
        iis=iis,
        statuses=statuses,
        ranges=np.array(ranges),
        omega=qp.mpc_config.omega,
        discount=qp.structure.discount,
        fell=monitor.fall,
        drift=lipm_drift(np.array(ticks), case, qp.mpc_config.omega),
        # re-planned every 1, 10, 50 ticks and every dT (0.1 s, the plan's first sample, as
        # the separate planner)
        # (not on the grid: these test the reading that led to it, from the default's state)
        lipm_alone={}
        if grid
        else {
            n: lipm_alone(np.array(ticks), case, qp, n)
            for n in (1, 10, 50, round(qp.mpc_config.dt / qp.control_period))
        },
        lipm_alone_aligned=math.nan if grid else lipm_alone_aligned(np.array(ticks), case, qp),
    )


def lipm_alone(ticks: np.ndarray, case, qp, replan_ticks: int = 1) -> float:
    """The MPC's closed loop on the LIPM alone from the robot's MPC state at the push's end:
    re-planned every `replan_ticks` ticks h (1: as the unified QP's tick), U_0 held between
    re-plans, the LIPM advanced each tick under the synthesis ZMP x_z0 + lead U_0
    (lipm_studies.py synthesis_zmp). Returns the time [s] its MPC first turns infeasible (nan:
    not before the run's end)."""
    from drake_biped.planning.lipm import lipm_state_at
    from drake_biped.planning.lipm_mpc import InfeasiblePlanError, LipmMpc

    mpc = LipmMpc(qp.mpc_config, qp.schedule)
    h, lead, omega = qp.control_period, qp.zmp_lead, qp.mpc_config.omega
    k = int(np.searchsorted(ticks[:, 0], case.t_push + case.duration))
    t, x_c, v_c, x_z0 = ticks[k, :4]
    U, tick = None, 0
    while t < zpl.END:
        if tick % replan_ticks == 0:
            try:
                U = mpc.plan(t, np.array([x_c, v_c, x_z0]), U).U
            except InfeasiblePlanError:
                return float(t)
        tick += 1
        x_c, v_c, _ = lipm_state_at(np.array([x_c, v_c, x_z0 + lead * U[0]]), 0.0, h, omega)
        x_z0 += h * U[0]
        t = round(t + h, 9)
    return math.nan


def aligned_plan(qp, t: float, x0: np.ndarray) -> np.ndarray | None:
    """U of the MPC's problem (eq. 36 with the COM goal, eq. 28's bounds, r = 0) on the sample
    grid k dT: its first sample ends at the next grid point after t (or one dT later when that
    is under half a tick away), the others dT apart; the horizon N samples. None: infeasible.
    (A study's stand-in for re-planning on the grid, to test that reading on the LIPM alone.)"""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    from drake_biped.planning.lipm import discrete_lipm

    cfg, s, schedule = qp.mpc_config, qp.structure, qp.schedule
    dt, n, omega = cfg.dt, cfg.horizon_steps, cfg.omega
    first = (math.floor(t / dt + 1e-9) + 1) * dt - t
    if first < 0.5 * qp.control_period:
        first += dt
    times = t + first + dt * np.arange(n)  # t_1 .. t_N
    steps = [discrete_lipm(omega, first, cfg.discretization)] + [
        discrete_lipm(omega, dt, cfg.discretization)
    ] * (n - 1)
    A_bar, B_bar = np.zeros((n, 3, 3)), np.zeros((n, 3, n))
    A_k, B_k = np.eye(3), np.zeros((3, n))
    for k, (A, B) in enumerate(steps):
        A_k, B_k = A @ A_k, A @ B_k
        B_k[:, k] += B
        A_bar[k], B_bar[k] = A_k, B_k
    edges = np.concatenate([[t], times, [times[-1] + dt]])
    lo, hi = schedule.zmp_bounds_over(edges[:-2] + 1e-9, edges[2:] - 1e-9)
    goal = schedule.desired_zmp(times)
    xi_tail = float(s.tail_weights @ schedule.desired_zmp(times[-1] + s.tail_offsets))
    c_xi, c_zeta = np.array([1.0, 1.0 / omega, 0.0]), np.array([1.0, -1.0 / omega, 0.0])
    discount = math.exp(-omega * (times[-1] - t))
    prog = MathematicalProgram()
    U = prog.NewContinuousVariables(n, "U")
    Z_rows, Z_off = B_bar[:, 2, :], A_bar[:, 2, :] @ x0
    zeta_row, zeta_off = c_zeta @ B_bar[-1], float(c_zeta @ A_bar[-1] @ x0)
    prog.AddQuadraticCost(
        2.0 * (cfg.w1 * np.eye(n) + cfg.w2 * Z_rows.T @ Z_rows)
        + 2.0 * cfg.w_goal * np.outer(zeta_row, zeta_row),
        2.0 * cfg.w2 * Z_rows.T @ (Z_off - goal)
        + 2.0 * cfg.w_goal * (zeta_off - goal[-1]) * zeta_row,
        U,
        is_convex=True,
    )
    prog.AddLinearConstraint(Z_rows, lo - Z_off, hi - Z_off, U)
    xi_row, xi_off = c_xi @ B_bar[-1], float(c_xi @ A_bar[-1] @ x0)
    prog.AddLinearEqualityConstraint(discount * xi_row[None, :], [discount * (xi_tail - xi_off)], U)
    result = ClarabelSolver().Solve(prog)
    return result.GetSolution(U) if result.is_success() else None


def lipm_alone_aligned(ticks: np.ndarray, case, qp) -> float:
    """As lipm_alone every tick, with `aligned_plan`'s grid-aligned problem (checked against
    LipmMpc's own plan at the grid points, where the two problems are the same)."""
    from drake_biped.planning.lipm import lipm_state_at
    from drake_biped.planning.lipm_mpc import LipmMpc

    mpc = LipmMpc(qp.mpc_config, qp.schedule)
    h, lead, omega = qp.control_period, qp.zmp_lead, qp.mpc_config.omega
    k = int(np.searchsorted(ticks[:, 0], case.t_push + case.duration))
    t, x_c, v_c, x_z0 = ticks[k, :4]
    while t < zpl.END:
        U = aligned_plan(qp, t, np.array([x_c, v_c, x_z0]))
        if U is None:
            return float(t)
        if abs(t / qp.mpc_config.dt - round(t / qp.mpc_config.dt)) < 1e-6:  # on the grid
            own = mpc.plan(t, np.array([x_c, v_c, x_z0])).U
            if np.max(np.abs(U - own)) > 1e-6:
                raise RuntimeError(f"aligned_plan differs from LipmMpc's plan at t = {t} s")
        x_c, v_c, _ = lipm_state_at(np.array([x_c, v_c, x_z0 + lead * U[0]]), 0.0, h, omega)
        x_z0 += h * U[0]
        t = round(t + h, 9)
    return math.nan


def lipm_drift(ticks: np.ndarray, case, omega: float) -> dict:
    """How far the full model's capture point left the LIPM's between the push's end and the
    first failed tick: the measured xi = x_c + xdot_c / omega against the LIPM's, integrated
    tick by tick (xi_dot = omega (xi - x_z), x_z the synthesis ZMP of the tick before; the
    synthesis row asks the full model for exactly that)."""
    t, xc, vc, _, zmp, ok = ticks.T
    _, first = np.unique(t, return_index=True)  # t = 0 ticks twice (initialization)
    t, xc, vc, zmp, ok = t[first], xc[first], vc[first], zmp[first], ok[first]
    xi = xc + vc / omega
    start = int(np.searchsorted(t, case.t_push + case.duration))
    fails = np.flatnonzero(ok[start:] < 0.5)
    if not len(fails):
        return {}
    stop = start + int(fails[0])
    dt = np.diff(t[start : stop + 1])
    predicted = omega * (xi[start:stop] - zmp[start:stop]) * dt  # each tick's LIPM step
    measured = np.diff(xi[start : stop + 1])
    return dict(
        t0=float(t[start]),
        t1=float(t[stop]),
        xi_change=float(xi[stop] - xi[start]),
        lipm_change=float(np.sum(predicted)),
        departure=float(np.sum(measured - predicted)),
    )


def report(r: dict) -> None:
    kept = r["kept"]
    case = r["case"]
    print(f"\n== {r['name']}: {case.impulse:+g} N s at {case.t_push:.2f} s ==")
    if not kept:
        print("  no failed tick")
        return
    n = len(kept)
    t = np.array([k.t for k in kept])
    print(
        f"  failed ticks kept: {n} ({t[0]:.3f} .. {t[-1]:.3f} s); statuses: "
        + ", ".join(f"{s} {c}" for s, c in r["statuses"].items())
    )
    print("  | group dropped | feasible without it | infeasible | unclear (ticks) |")
    print("  |---|---|---|---|")
    for g in groups_of(kept[0]):
        c = [r["single"].get((g, x), 0) for x in ("feasible", "infeasible", "unclear")]
        print(f"  | {g} | {c[0]} | {c[1]} | {c[2]} |")
    print("  | minimal conflicting groups (deletion filter) | ticks |")
    print("  |---|---|")
    for s, c in r["iis"].most_common():
        print(f"  | {s} | {c} |")
    lo, hi = r["ranges"][:, 0], r["ranges"][:, 1]
    outside = (lo > 0) | (hi < 0)
    print(
        f"  MPC alone (ZMP bounds + r = 0): r's reachable range excludes 0 on "
        f"{int(np.sum(outside))} / {n} ticks"
    )
    # The capture point against the first sample's bound on the pushed side, over the failed ticks.
    xi = np.array([k.x0[0] + k.x0[1] / r["omega"] for k in kept])
    if case.impulse > 0:
        past = xi - np.array([k.zmp_hi[0] for k in kept])
    else:
        past = np.array([k.zmp_lo[0] for k in kept]) - xi
    print(
        f"  capture point past the first sample's bound on the pushed side: "
        f"{past[0] * 1e3:+.1f} mm at the first failed tick, {np.min(past) * 1e3:+.1f} .. "
        f"{np.max(past) * 1e3:+.1f} mm over the failed ticks"
    )
    d = r["drift"]
    if d:
        print(
            f"  from the push's end ({d['t0']:.3f} s) to the first failed tick ({d['t1']:.3f} s) "
            f"the capture point moved {d['xi_change'] * 1e3:+.1f} mm: the LIPM's step under the "
            f"synthesis ZMP {d['lipm_change'] * 1e3:+.1f} mm, the full model's departure from it "
            f"{d['departure'] * 1e3:+.1f} mm"
        )
    alone = ", ".join(
        f"every {n} ticks: " + ("never" if math.isnan(t) else f"{t:.3f} s")
        for n, t in r["lipm_alone"].items()
    )
    if alone:
        aligned = r["lipm_alone_aligned"]
        print(
            f"  the MPC on the LIPM alone from the robot's state at the push's end, infeasible "
            f"from (re-planned {alone}); re-planned every tick on the sample grid "
            f"(aligned_plan): " + ("never" if math.isnan(aligned) else f"{aligned:.3f} s")
        )
    k0 = kept[0]
    xi0 = k0.x0[0] + k0.x0[1] / r["omega"]
    print(
        f"  first failed tick t = {k0.t:.3f} s: x_c {k0.x0[0]:.4f} m, xdot_c {k0.x0[1]:+.3f} m/s, "
        f"x_z0 {k0.x0[2]:.4f} m, xi {xi0:.4f} m; first sample's ZMP bounds "
        f"[{k0.zmp_lo[0]:.4f}, {k0.zmp_hi[0]:.4f}] m; r range "
        f"[{lo[0] / r['discount']:+.4f}, {hi[0] / r['discount']:+.4f}] m undiscounted"
    )


def walk_scenario(name: str, penalty: float | None, grid: bool = False, min_first=None):
    """("nominal" or a pushed case of CASES, the capture penalty, the MPC re-planned on its
    sample grid, task.mpc_on_grid, and its shortest first sample, task.mpc_grid_min_first):
    the scenario, validated."""
    from faults import shortened

    from drake_biped.scenario import load_scenario, validate

    base = load_scenario(SOFT)
    if name == "nominal":
        s = base
    else:
        pushed = zpl.scenario_of(zpl.CASES[name])  # the push and torque limit of the case
        s = dataclasses.replace(base, push=pushed.push, controller=pushed.controller)
        s = shortened(s, WALK_STEPS)
    s = dataclasses.replace(
        s,
        name=f"{name}_{'hard' if penalty is None else f'p{penalty:g}'}{'_grid' if grid else ''}",
        task=dataclasses.replace(
            s.task, capture_penalty=penalty, mpc_on_grid=grid, mpc_grid_min_first=min_first
        ),
    )
    return validate(s, f"{SOFT.name}: {name}, capture_penalty {penalty}, mpc_on_grid {grid}")


@contextlib.contextmanager
def capture_slacks():
    """Each solved tick's |capture_slack| (undiscounted by the MPC's lam^-N)."""
    from drake_biped.control.unified_qp import UnifiedQp

    slacks, solution = [], UnifiedQp.solution

    def recording(self, blocks, result, snap, zmp_state):
        sol = solution(self, blocks, result, snap, zmp_state)
        if sol.ok:
            slacks.append(float(np.max(np.abs(sol.capture_slack))) / self.structure.discount)
        return sol

    UnifiedQp.solution = recording
    try:
        yield slacks
    finally:
        UnifiedQp.solution = solution


def walk_row(name: str, penalty: float | None, grid: bool = False, min_first=None) -> dict:
    from drake_biped.analysis.judge import judge, run_geometry, summarize
    from drake_biped.run import simulate

    scenario = walk_scenario(name, penalty, grid, min_first)
    with capture_slacks() as slacks:
        simulation = simulate(scenario, progress=False)
    log, run = simulation.log, simulation.run
    found, _ = judge(log, run_geometry(scenario))
    summary = summarize(scenario, log, run, found)
    slacks = np.array(slacks)
    return {
        "case": name,
        "penalty": penalty,
        "grid": grid,
        "grid_min_first": min_first,
        "survived": not run["fell"] and not run["stopped_early"],
        "fall_time": run["fall"]["time"] if run["fell"] else None,
        "steps": f"{found['steps_completed']}/{found['steps_scheduled']}",
        "distance_m": found["com_final_m"][0] - found["com_initial_m"][0],
        "zmp_excursion_mm": 1e3 * found["zmp_excursion_max_m"],
        "qp_failures": summary["qp_failures"],
        "slack_ticks": int(np.sum(slacks > 1e-6)),
        "slack_max_m": float(np.max(slacks, initial=0.0)),
    }


# (case, capture penalty, on the grid, shortest first sample): the hard rows, the priced rows,
# the hard rows re-planned on the MPC's sample grid (task.mpc_on_grid), with first samples from
# half a tick (the default) or from dT / 2 = 0.05 s
VARIANTS = {
    "hard": (None, False, None),
    "priced": (1000.0, False, None),
    "grid": (None, True, None),
    "grid_half_dt": (None, True, 0.05),
}
WALKS = [(name, *v) for name in (*CASES, "nominal") for v in VARIANTS.values()]


def walks(output: Path, variants=tuple(VARIANTS), cases=(*CASES, "nominal")) -> None:
    import json

    output.mkdir(parents=True, exist_ok=True)
    rows_file = output / "rows.jsonl"
    saved = {}
    if rows_file.is_file():
        for line in rows_file.read_text().splitlines():
            row = json.loads(line)
            key = (row["case"], row["penalty"], row.get("grid", False))
            saved[(*key, row.get("grid_min_first"))] = row
    chosen = [VARIANTS[v] for v in variants]
    todo = [key for key in WALKS if key[1:] in chosen and key[0] in cases]
    for key in todo:
        if key not in saved:
            print(f"walking {key} ...", file=sys.stderr, flush=True)
            saved[key] = walk_row(*key)
            with rows_file.open("a") as f:
                f.write(json.dumps(saved[key]) + "\n")
    print(
        "| walk | MPC rows | survived | steps | distance [m] | ZMP excursion [mm] | QP failures "
        "| ticks on the slack | largest miss [m] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for key in todo:
        r = saved[key]
        label = "nominal (10 steps)" if r["case"] == "nominal" else _walk_label(r["case"])
        rows = "hard" if r["penalty"] is None else f"p = {r['penalty']:g} 1/m"
        rows += ", on the grid" if r.get("grid") else ""
        rows += f" (tau >= {r['grid_min_first']:g} s)" if r.get("grid_min_first") else ""
        survived = "yes" if r["survived"] else f"no (fall at {r['fall_time']:.2f} s)"
        print(
            f"| {label} | {rows} | {survived} | {r['steps']} | {r['distance_m']:.3f} | "
            f"{r['zmp_excursion_mm']:.1f} | {r['qp_failures']} | {r['slack_ticks']} | "
            f"{r['slack_max_m']:.3g} |"
        )


def _walk_label(name: str) -> str:
    case = zpl.CASES[name]
    limit = f", {case.torque_limit:g} N m" if case.torque_limit else ""
    return f"{case.impulse:+g} N s at {case.t_push:g} s{limit} ({WALK_STEPS} steps)"


def multipliers(duration: float = 12.0, every: int = 50) -> None:
    from pydrake.solvers import ClarabelSolver, MathematicalProgram
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_biped.control.unified_qp import UnifiedQp
    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario

    scenario = dataclasses.replace(load_scenario(zpl.SCENARIOS["unified"]), duration=duration)
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    built.set_initial_state(simulator.get_mutable_context())
    qps, count, solution = [], [0], UnifiedQp.solution

    def recording(self, blocks, result, snap, zmp_state):
        count[0] += 1
        if count[0] % every == 0:
            qps.append(recorded(blocks))
        return solution(self, blocks, result, snap, zmp_state)

    UnifiedQp.solution = recording
    try:
        simulator.Initialize()
        simulator.AdvanceTo(duration)
    finally:
        UnifiedQp.solution = solution
    duals = []
    for qp in qps:
        prog = MathematicalProgram()
        z = prog.NewContinuousVariables(len(qp.f), "z")
        prog.AddQuadraticCost(qp.H, qp.f, z, is_convex=True)
        finite = np.isfinite(qp.lb) | np.isfinite(qp.ub)
        prog.AddLinearConstraint(qp.A[finite], qp.lb[finite], qp.ub[finite], z)
        row = prog.AddLinearEqualityConstraint(qp.A_eq[:1], qp.b_eq[:1], z)  # r = 0
        prog.AddLinearEqualityConstraint(qp.A_eq[1:], qp.b_eq[1:], z)
        result = ClarabelSolver().Solve(prog)
        if result.is_success():
            duals.append(float(result.GetDualSolution(row)[0]))
    d = np.abs(np.array(duals))
    print(
        f"r = 0's multiplier over {len(d)} ticks of the nominal walk's first {duration:g} s: "
        f"|lambda| max {d.max():.3g}, 99th percentile {np.percentile(d, 99):.3g}, median "
        f"{np.median(d):.3g} [1/m]"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "cases", nargs="*", help=f"of {', '.join(CASES)} (default: all; --walks: and nominal)"
    )
    parser.add_argument("--limit", type=int, default=100000, help="failed ticks kept per case")
    parser.add_argument("--walks", action="store_true", help="the capture-penalty walk table")
    parser.add_argument(
        "--variants",
        nargs="+",
        choices=tuple(VARIANTS),
        default=tuple(VARIANTS),
        help="the walks' MPC rows: hard, priced (capture_penalty), grid (hard, mpc_on_grid), "
        "grid_half_dt (grid, mpc_grid_min_first 0.05 s)",
    )
    parser.add_argument("--output", type=Path, default=OUTPUT, help="the walks' rows")
    parser.add_argument("--multipliers", action="store_true", help="r = 0's multiplier, nominal")
    parser.add_argument("--grid", action="store_true", help="the cases with task.mpc_on_grid")
    args = parser.parse_args(argv)
    if args.multipliers:
        multipliers()
        return 0
    if args.walks:
        walks(args.output, args.variants, args.cases or (*CASES, "nominal"))
        return 0
    for name in args.cases or CASES:
        print(f"simulating {name} ...", file=sys.stderr, flush=True)
        report(analyse(name, args.limit, args.grid))
    return 0


if __name__ == "__main__":
    sys.exit(main())
