"""Cross-check of the LIPM-MPC against Drake's closed-form ZMP planner (`pydrake.planning`).

`ZmpPlanner` (Tedrake et al. 2015) solves, in closed form, the infinite-horizon LQR problem of
tracking a ZMP reference y_d(t) with the same LIPM: cost (y - y_d)' Qy (y - y_d) + u' R u with
u = xddot_c; with a small R (1e-4) its ZMP follows the reference within ~2 mm (DRAKE_NOTES), and
its COM is the bounded ("anticipative") response to it. We give it our schedule's desired ZMP,
exactly (the smoothstep transfers are cubic Hermite segments with zero end slopes), in 2-D
(y = 0) from the same initial COM state.

Where they must differ: our MPC does not track the reference closely. Eq. 36 with the default
weights w1 = 1 on the ZMP rate and w2 = 0.1 on the ZMP error (the values of the source's
COM_replan.m, whose w2 weights the COM instead: MpcConfig.cost) gives a tracking time constant of
sqrt(w1 / w2) ~ 3 s, so the MPC's ZMP rides the bounds of eq. 28 and smooths the steps (a few cm
from the reference), while the ZmpPlanner, with no ZMP inequality constraints at all, follows the
reference and would follow it out of the support if asked. Its horizon is infinite, ours is 3 s
with a capture-point condition standing in for the rest, and its ZMP is smooth where ours is
piecewise linear. Both COMs obey eq. 25; for bounded responses the COM is the ZMP smoothed by
the kernel (omega / 2) e^{-omega |t - s|}, of unit area, so their COM difference cannot exceed
their largest ZMP difference (plus the decaying response to the initial state). The check reports
both, and with tracking weights (w1 small, w2 large) both planners must agree to millimetres.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.planning import ZmpPlanner
from pydrake.trajectories import PiecewisePolynomial

from drake_biped.planning.gait import GaitSchedule
from drake_biped.planning.lipm_mpc import ClosedLoopResult


def desired_zmp_trajectory(schedule: GaitSchedule, hold: float = 1.0) -> PiecewisePolynomial:
    """The schedule's desired ZMP as a 2-D PiecewisePolynomial [x; y = 0] [m], exactly.

    A constant segment of `hold` seconds of standing is appended: ZmpPlanner wants a reference
    that ends stationary (it warns otherwise), the final transfer ends only with zero slope.
    """
    times, values = schedule.zmp_breakpoints()
    times, values = np.append(times, times[-1] + hold), np.append(values, values[-1])
    samples = np.vstack([values, np.zeros_like(values)])
    return PiecewisePolynomial.CubicHermite(times, samples, np.zeros_like(samples))


@dataclasses.dataclass
class ZmpPlannerComparison:
    """Our closed-loop LIPM walk next to Drake's ZmpPlanner, on a common time grid.

    Attributes:
        times [s]; com_mpc, com_drake [m]; zmp_mpc, zmp_drake, zmp_reference [m].
        max_com_difference [m] and its time [s]; max_zmp_difference [m] (MPC vs Drake).
        drake_zmp_bound_violation: how far Drake's ZMP leaves the support [m] (0 if never).
    """

    times: np.ndarray
    com_mpc: np.ndarray
    com_drake: np.ndarray
    zmp_mpc: np.ndarray
    zmp_drake: np.ndarray
    zmp_reference: np.ndarray
    max_com_difference: float
    time_of_max_com_difference: float
    max_zmp_difference: float
    drake_zmp_bound_violation: float


def compare_with_zmp_planner(
    result: ClosedLoopResult,
    schedule: GaitSchedule,
    com_height: float,
    g: float = 9.81,
    R: float = 1e-4,
    step: float = 0.01,
) -> ZmpPlannerComparison:
    """Plans the same walk with ZmpPlanner and compares COM and ZMP over the closed loop's times.

    Args:
        result: our closed-loop LIPM walk (simulate_closed_loop).
        schedule: its gait schedule (the desired ZMP given to ZmpPlanner).
        com_height: z0 [m]; g: gravity [m/s^2] (the same as the MPC's).
        R: ZmpPlanner's weight on xddot_c^2 (times the identity; Qy is the identity).
        step: the comparison grid [s].
    """
    planner = ZmpPlanner()
    x0 = result.states[0]
    planner.Plan(
        desired_zmp_trajectory(schedule),
        np.array([x0[0], 0.0, x0[1], 0.0]),
        com_height,
        g,
        np.eye(2),
        R * np.eye(2),
    )
    times, X = result.dense(step)
    com_drake = np.array([planner.get_nominal_com(t)[0] for t in times])
    comdd_drake = np.array([planner.get_nominal_comdd(t)[0] for t in times])
    zmp_drake = com_drake - com_height / g * comdd_drake
    com_diff = np.abs(X[:, 0] - com_drake)
    k = int(np.argmax(com_diff))
    lo, hi = schedule.zmp_bounds(times)
    return ZmpPlannerComparison(
        times=times,
        com_mpc=X[:, 0],
        com_drake=com_drake,
        zmp_mpc=X[:, 2],
        zmp_drake=zmp_drake,
        zmp_reference=schedule.desired_zmp(times),
        max_com_difference=float(com_diff[k]),
        time_of_max_com_difference=float(times[k]),
        max_zmp_difference=float(np.max(np.abs(X[:, 2] - zmp_drake))),
        drake_zmp_bound_violation=float(max(np.max(lo - zmp_drake), np.max(zmp_drake - hi), 0.0)),
    )
