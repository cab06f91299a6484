"""Plans a walk with the LIPM-MPC in closed loop on the LIPM itself; writes a figure and a summary.

The figure is the left half of the chapter's Fig. 1 for the LIPM alone: COM, ZMP, the ZMP bounds
and a few predicted horizons against time, with Drake's ZmpPlanner COM for comparison.

    python apps/plan_lipm.py --steps 10 --output results/plan_lipm [--terminal] [--solver osqp]
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped import cli
from drake_biped.control.qp import QP_SOLVERS  # noqa: E402
from drake_biped.planning.gait import GaitConfig, GaitSchedule  # noqa: E402
from drake_biped.planning.lipm import DISCRETIZATIONS  # noqa: E402
from drake_biped.planning.lipm_mpc import LipmMpc, MpcConfig, simulate_closed_loop  # noqa: E402
from drake_biped.planning.zmp_planner_check import compare_with_zmp_planner  # noqa: E402

SNAPSHOT_TIMES = (0.5, 4.5, 12.0, 25.0)  # [s] plans drawn in the figure (those within the walk)


def plot(result, schedule, comparison, path: Path) -> None:
    t, X = result.dense(0.01)
    lo, hi = schedule.zmp_bounds(t)
    fig, (ax, axv) = plt.subplots(2, 1, figsize=(11, 7), sharex=True, height_ratios=(3, 1))
    ax.fill_between(t, lo, hi, step="post", color="0.88", label="ZMP bounds (support)")
    ax.plot(t, schedule.desired_zmp(t), "k--", lw=0.8, label="desired ZMP $X_z^{goal}$")
    ax.plot(t, X[:, 0], "C0", lw=3, alpha=0.6, label="COM $x_c$ (MPC)")
    ax.plot(t, X[:, 2], "C3", lw=1.2, label="ZMP $x_z$ (MPC)")
    ax.plot(comparison.times, comparison.com_drake, "C2", lw=1, label="COM, Drake ZmpPlanner")
    for i, t_snap in enumerate(s for s in SNAPSHOT_TIMES if s < result.times[-1]):
        dt = result.times[1] - result.times[0]
        plan = result.plans[int(round((t_snap - result.times[0]) / dt))]
        label = "predicted horizons" if i == 0 else None
        ax.plot(plan.times, plan.X[:, 0], "C0:", lw=1, label=label)
        ax.plot(plan.times, plan.X[:, 2], "C3:", lw=1)
        ax.plot(plan.times[0], plan.X[0, 0], "C0o", ms=4)
    ax.set_ylabel("x [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"LIPM-MPC walk in closed loop on the LIPM: {schedule.config.num_steps} steps")
    axv.plot(t, X[:, 1], "C0", label="COM velocity (MPC)")
    axv.set_ylabel("xdot [m/s]")
    axv.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main() -> None:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10, help="forward steps (default 10)")
    parser.add_argument("--output", type=Path, default=Path("results/plan_lipm"))
    parser.add_argument("--terminal", action="store_true", help="terminal COM equalities on")
    parser.add_argument("--solver", choices=QP_SOLVERS, default="clarabel")
    parser.add_argument("--discretization", choices=DISCRETIZATIONS, default="exact")
    parser.add_argument(
        "--com-height", type=float, default=0.653, help="LIPM z0 [m] (zmp_walking.yaml's robot)"
    )
    args = parser.parse_args()

    schedule = GaitSchedule(GaitConfig(num_steps=args.steps))
    config = MpcConfig(
        com_height=args.com_height,
        terminal_constraints=args.terminal,
        solver=args.solver,
        discretization=args.discretization,
    )
    result = simulate_closed_loop(LipmMpc(config, schedule), np.zeros(3))
    comparison = compare_with_zmp_planner(result, schedule, config.com_height, config.g)

    args.output.mkdir(parents=True, exist_ok=True)
    summary = {
        "mpc_config": dataclasses.asdict(config),
        "gait_config": dataclasses.asdict(schedule.config),
        "final_midpoint_m": schedule.final_midpoint,
        **result.metrics(schedule),
        "zmp_planner_max_com_difference_m": comparison.max_com_difference,
        "zmp_planner_max_com_difference_time_s": comparison.time_of_max_com_difference,
        "zmp_planner_max_zmp_difference_m": comparison.max_zmp_difference,
        "zmp_planner_zmp_bound_violation_m": comparison.drake_zmp_bound_violation,
    }
    (args.output / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(result, schedule, comparison, args.output / "plan_lipm.png")
    print(f"wrote {args.output / 'plan_lipm.png'} and {args.output / 'summary.json'}")
    for key in (
        "zmp_bound_violation_m",
        "mean_com_advance_m",
        "final_com_error_m",
        "terminal_residual_max",
        "zmp_planner_max_com_difference_m",
        "solve_time_median_ms",
        "solve_time_p99_ms",
    ):
        print(f"  {key}: {summary[key]}")


if __name__ == "__main__":
    sys.exit(cli.run(main))
