"""The LIPM-MPC solved: a QP built once and updated in place, and its receding-horizon loop.

`LipmMpc` turns each `MpcProblem` (lipm_mpc_problem.py, eqs. 27, 28, 36) into coefficients of one
pre-built `ParametricQp` per horizon structure, solves it (Clarabel or OSQP, warm-started) and
checks the solution before returning it as an `MpcPlan`; `simulate_closed_loop` runs it in receding
horizon on the exact LIPM, the plain Python API that plans a walk without a diagram.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from drake_biped.control.qp import ParametricQp
from drake_biped.planning.gait import GaitSchedule
from drake_biped.planning.lipm import LipmPrediction, lipm_state_at
from drake_biped.planning.lipm_mpc_problem import (
    CaptureRegion,
    MpcConfig,
    MpcProblem,
    MpcStructure,
    build_mpc_problem,
)

__all__ = [
    "CaptureRegion",
    "ClosedLoopResult",
    "InfeasiblePlanError",
    "LipmMpc",
    "MpcConfig",
    "MpcPlan",
    "MpcProblem",
    "MpcStructure",
    "build_mpc_problem",
    "interpolate_plan",
    "simulate_closed_loop",
]


class InfeasiblePlanError(RuntimeError):
    """The MPC cannot keep the ZMP inside its bounds (and meet the terminal goal) from x0 at t0.

    Attributes:
        t0: the plan's start time [s].
        reason: what failed.
    """

    def __init__(self, t0: float, reason: str):
        self.t0 = t0
        self.reason = reason
        super().__init__(f"LIPM-MPC plan at t0 = {t0:.3f} s is infeasible: {reason}")


@dataclasses.dataclass
class MpcPlan:
    """A solved plan.

    Attributes:
        t0: start time [s]; times: t_0 .. t_N [s].
        X: the states x_0 .. x_N, (N+1, 3), [x_c [m], xdot_c [m/s], x_z [m]], x_0 included.
        U: the ZMP rates u_0 .. u_{N-1} [m/s].
        zmp_lo, zmp_hi, zmp_goal: the ZMP bounds and reference at t_1 .. t_N [m].
        com_goal: x_c^goal [m]; terminal_residual: max |x_c,N - goal|, |xdot_c,N| [m, m/s] when
            the terminal equalities are on, else None; dcm_residual: r [m].
        bound_violation: the largest ZMP bound violation of the samples [m] (<= tolerance).
        status, solve_time [s] (the solver's), wall_time [s] (the whole plan()), iterations.
    """

    t0: float
    times: np.ndarray
    X: np.ndarray
    U: np.ndarray
    zmp_lo: np.ndarray
    zmp_hi: np.ndarray
    zmp_goal: np.ndarray
    com_goal: float
    terminal_residual: float | None
    dcm_residual: float
    bound_violation: float
    status: str
    solve_time: float
    wall_time: float
    iterations: int
    omega: float

    def state_at(self, t: float) -> np.ndarray:
        """The plan's state at time t [s], interpolated with the exact continuous LIPM."""
        return interpolate_plan(self.X, self.U, t - self.t0, self.times[1] - self.t0, self.omega)


def interpolate_plan(
    X: np.ndarray, U: np.ndarray, t_rel: float, dt: float, omega: float
) -> np.ndarray:
    """A plan's state t_rel [s] after its start: the exact LIPM from sample k with u_k held.

    Before the start it returns x_0; after the end of the horizon, the terminal state x_N.
    Between samples this is the continuous solution of eq. 25, not a linear interpolation (for a
    plan made with the Euler model it reaches the next sample off by Euler's one-step error).
    Its float twin for one instant of the plan vector, the tick's: lipm_mpc_planner's
    plan_com_reference (the same branches and operations; tests/test_lipm_mpc_planner.py keeps
    the two equal to the bit).
    """
    n = len(U)
    if t_rel <= 0.0:
        return X[0].copy()
    k = int(t_rel / dt)
    if k >= n:
        return X[n].copy()
    return lipm_state_at(X[k], U[k], t_rel - k * dt, omega)


class LipmMpc:
    """The LIPM-MPC: one pre-built `ParametricQp` per horizon structure, updated in place.

    Args:
        config: the MPC parameters.
        schedule: the walk whose ZMP bounds and reference the plans follow.
    """

    def __init__(self, config: MpcConfig, schedule: GaitSchedule):
        self.config = config
        self.schedule = schedule
        self.structure = MpcStructure(config)
        self.capture_region = CaptureRegion(schedule, config.omega)
        self._qps: dict[tuple[int, int], ParametricQp] = {}
        self._qp()  # build it now, not in the first control tick

    @property
    def prediction(self) -> LipmPrediction:
        return self.structure.prediction

    def _qp(self) -> ParametricQp:
        n, n_eq = self.config.horizon_steps, self.structure.num_eq
        qp = self._qps.get((n, n_eq))
        if qp is None:
            qp = ParametricQp(n, n, n_eq, solver=self.config.solver, name="u")
            self._qps[(n, n_eq)] = qp
        return qp

    def problem(self, t0: float, x0: np.ndarray) -> MpcProblem:
        """The condensed problem at (t0, x0), without solving it."""
        return build_mpc_problem(self.structure, self.schedule, t0, x0)

    def plan(self, t0: float, x0: np.ndarray, initial_guess: np.ndarray | None = None) -> MpcPlan:
        """Plans from x0 = [x_c, xdot_c, x_z] at t0 [s]; raises InfeasiblePlanError.

        The solution is checked after the solve against the ZMP bounds, the terminal equalities
        (when on) and the capture region at t_N (a safety net: r = 0 and the terminal equalities
        both put the capture point inside it); no plan that misses them by more than the
        configured tolerances is ever returned.

        Args:
            t0: the start time [s].
            x0: the initial state.
            initial_guess: a warm start for U (e.g. the last plan shifted by one sample); default
                the last solution of this QP.
        """
        start = time.perf_counter()
        cfg = self.config
        prob = self.problem(t0, x0)
        qp = self._qp()
        qp.update(
            prob.H,
            prob.f,
            prob.A_ineq,
            prob.lb,
            prob.ub,
            prob.A_eq if qp.num_eq else None,
            prob.b_eq if qp.num_eq else None,
        )
        result = qp.solve(initial_guess)
        what = "the ZMP bounds with " + (
            "the terminal COM position and zero velocity"
            if cfg.terminal_constraints
            else "the capture-point condition r = 0"
        )
        if not result.ok:
            raise InfeasiblePlanError(
                t0,
                f"the solver ({cfg.solver}) returned {result.status} for {what} over "
                f"[{t0:.3f}, {prob.times[-1]:.3f}] s from x0 = "
                f"{np.array2string(prob.x0, precision=4)}",
            )
        U = result.x
        X = prob.predict(U)
        if not np.all(np.isfinite(X)):
            raise InfeasiblePlanError(t0, "the solution is not finite")
        excess = np.maximum(prob.zmp_lo - X[1:, 2], X[1:, 2] - prob.zmp_hi)
        k = int(np.argmax(excess))
        violation = max(float(excess[k]), 0.0)
        if violation > cfg.bound_tolerance:
            raise InfeasiblePlanError(
                t0,
                f"the solution's ZMP {X[k + 1, 2]:.4f} m leaves [{prob.zmp_lo[k]:.4f}, "
                f"{prob.zmp_hi[k]:.4f}] m by {violation:.2e} m at t = {prob.times[k + 1]:.3f} s",
            )
        terminal = None
        if cfg.terminal_constraints:
            terminal = max(abs(X[-1, 0] - prob.com_goal), abs(X[-1, 1]))
            if terminal > cfg.terminal_tolerance:
                raise InfeasiblePlanError(
                    t0,
                    f"the terminal COM misses x_c^goal = {prob.com_goal:.4f} m, velocity 0 by "
                    f"{terminal:.2e} at t = {prob.times[-1]:.3f} s",
                )
        omega = self.structure.prediction.omega
        xi_n = X[-1, 0] + X[-1, 1] / omega
        cap_lo, cap_hi = self.capture_region(prob.times[-1])
        outside = max(cap_lo - xi_n, xi_n - cap_hi)
        if outside > cfg.capture_tolerance:
            raise InfeasiblePlanError(
                t0,
                f"the COM cannot be caught: the capture point at t = {prob.times[-1]:.3f} s, "
                f"{xi_n:.4f} m, lies {outside:.3f} m outside [{cap_lo:.4f}, {cap_hi:.4f}] m, the "
                "region from which the remaining steps can bring the COM to rest",
            )
        return MpcPlan(
            t0=float(t0),
            times=prob.times,
            X=X,
            U=U,
            zmp_lo=prob.zmp_lo,
            zmp_hi=prob.zmp_hi,
            zmp_goal=prob.zmp_goal,
            com_goal=prob.com_goal,
            terminal_residual=terminal,
            dcm_residual=prob.dcm_residual(U),
            bound_violation=violation,
            status=result.status,
            solve_time=result.solve_time,
            wall_time=time.perf_counter() - start,
            iterations=result.iterations,
            omega=omega,
        )


# ---- closed loop on the LIPM --------------------------------------------------------------------
@dataclasses.dataclass
class ClosedLoopResult:
    """The receding-horizon walk of the LIPM.

    Attributes:
        times: t_0 .. t_M [s], every dT; states: (M+1, 3); inputs: the applied u_i [m/s], (M,).
        plans: the plan made at each t_i, (M,).
        omega: [1/s].
    """

    times: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    plans: list[MpcPlan]
    omega: float

    def dense(self, step: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """(t, X): the exact continuous closed-loop trajectory every `step` [s], samples too."""
        dt = self.times[1] - self.times[0]
        per = max(1, int(round(dt / step)))
        taus = np.linspace(0.0, dt, per, endpoint=False)
        ts, xs = [], []
        for i, u in enumerate(self.inputs):
            ts.append(self.times[i] + taus)
            xs.append(lipm_state_at(self.states[i], u, taus, self.omega))
        ts.append(self.times[-1:])
        xs.append(self.states[-1:])
        return np.concatenate(ts), np.vstack(xs)

    def zmp_at(self, t: np.ndarray) -> np.ndarray:
        """The closed loop's ZMP at times t [s]: linear between samples (u held)."""
        dt = self.times[1] - self.times[0]
        k = np.clip(((t - self.times[0]) / dt).astype(int), 0, len(self.inputs) - 1)
        return self.states[k, 2] + self.inputs[k] * (t - self.times[k])

    def zmp_bound_violation(self, schedule: GaitSchedule) -> tuple[float, float]:
        """(largest violation [m], its time [s]) of the ZMP against the schedule's support.

        Exact: the ZMP is linear between samples and the bounds are constant within a phase, so
        the worst point of each piece is at a sample or at a phase change, where the ZMP is
        checked against the bounds on both sides.
        """
        t_end = self.times[-1]
        changes = np.array([p.t_start for p in schedule.phases[1:]])
        changes = changes[(changes > self.times[0]) & (changes < t_end)]
        t = np.concatenate([self.times[:-1], changes])
        zmp = self.zmp_at(t)
        excess = np.full(len(t), -np.inf)
        for side in (t, np.concatenate([self.times[:-1], changes - 1e-9])):
            lo, hi = schedule.zmp_bounds(side)
            excess = np.maximum(excess, np.maximum(lo - zmp, zmp - hi))
        k = int(np.argmax(excess))
        return max(float(excess[k]), 0.0), float(t[k])

    def metrics(self, schedule: GaitSchedule) -> dict:
        """The figures of merit of the walk, JSON-ready.

        zmp_bound_violation_m (largest, exact) and its time (of the closest approach when it is
        0); min_zmp_margin_m at the samples;
        com_at_touchdown_m (at every footstep's touchdown); com_advance_per_step_m (between
        consecutive forward-step touchdowns) and mean_com_advance_m ((COM at the end - COM at
        the start) / num_steps); final_com_error_m and final_com_velocity_mps at the end of the
        loop, against the schedule's final midpoint; terminal_residual_max (None when the
        terminal equalities are off), capture_residual_max |r| [m]; solver and plan() wall time
        median and p99 [ms].
        """
        violation, t_violation = self.zmp_bound_violation(schedule)
        lo, hi = schedule.zmp_bounds(self.times[1:])
        margin = float(np.min(np.minimum(self.states[1:, 2] - lo, hi - self.states[1:, 2])))
        touchdowns = np.array([f.t_touchdown for f in schedule.footsteps])
        touchdowns = touchdowns[touchdowns <= self.times[-1]]
        com_td = np.interp(touchdowns, self.times, self.states[:, 0])
        forward = com_td[: schedule.config.num_steps]
        solve = np.array([p.solve_time for p in self.plans])
        wall = np.array([p.wall_time for p in self.plans])
        residuals = [p.terminal_residual for p in self.plans if p.terminal_residual is not None]
        steps = max(schedule.config.num_steps, 1)
        return {
            "zmp_bound_violation_m": violation,
            "zmp_bound_violation_time_s": t_violation,
            "min_zmp_margin_m": margin,
            "com_at_touchdown_m": com_td.tolist(),
            "com_advance_per_step_m": np.diff(forward).tolist(),
            "mean_com_advance_m": float(self.states[-1, 0] - self.states[0, 0]) / steps,
            "final_time_s": float(self.times[-1]),
            "final_com_error_m": float(self.states[-1, 0] - schedule.final_midpoint),
            "final_com_velocity_mps": float(self.states[-1, 1]),
            "terminal_residual_max": max(residuals) if residuals else None,
            "capture_residual_max_m": float(max(abs(p.dcm_residual) for p in self.plans)),
            "solve_time_median_ms": 1e3 * float(np.median(solve)),
            "solve_time_p99_ms": 1e3 * float(np.percentile(solve, 99)),
            "wall_time_median_ms": 1e3 * float(np.median(wall)),
            "wall_time_p99_ms": 1e3 * float(np.percentile(wall, 99)),
            "num_plans": len(self.plans),
        }


def simulate_closed_loop(
    mpc: LipmMpc,
    x0: np.ndarray,
    t_final: float | None = None,
    t0: float = 0.0,
) -> ClosedLoopResult:
    """Runs the MPC in receding horizon on the LIPM: plan every dT, apply u_0 with the exact model.

    Args:
        mpc: the planner.
        x0: the LIPM state [x_c, xdot_c, x_z] at t0.
        t_final: the end time [s]; default the schedule's end time.
        t0: the start time [s].

    Raises InfeasiblePlanError from the first plan that fails (its message has the time).
    """
    dt = mpc.config.dt
    if t_final is None:
        t_final = mpc.schedule.end_time
    num = int(math.floor((t_final - t0) / dt + 1e-9))
    if num < 1:
        raise ValueError(f"t_final = {t_final} s leaves no MPC sample after t0 = {t0} s")
    omega = mpc.structure.prediction.omega
    times = t0 + dt * np.arange(num + 1)
    states = np.empty((num + 1, 3))
    states[0] = x0
    inputs = np.empty(num)
    plans = []
    for i in range(num):
        plan = mpc.plan(times[i], states[i])
        plans.append(plan)
        inputs[i] = plan.U[0]
        states[i + 1] = lipm_state_at(states[i], inputs[i], dt, omega)
    return ClosedLoopResult(times, states, inputs, plans, omega)
