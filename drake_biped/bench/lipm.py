"""Solve-time benchmark of the LIPM-MPC for several horizons and both QP solvers."""

from __future__ import annotations

import numpy as np

from drake_biped.control.qp import QP_SOLVERS
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc import LipmMpc, MpcConfig, simulate_closed_loop

# z0 [m]: a round height above AMBER 3's 0.63-0.65 m COM (the solve time barely depends on it).
BENCH_COM_HEIGHT = 0.8


def bench_lipm_mpc(
    horizons: tuple[int, ...] = (10, 30, 60),
    repeats: int = 2,
    solvers: tuple[str, ...] = QP_SOLVERS,
    com_height: float = BENCH_COM_HEIGHT,
    num_steps: int = 4,
) -> list[dict]:
    """Median and p99 of the solver's time and of plan()'s wall time, per horizon and solver.

    Each repeat plans a whole `num_steps` walk in closed loop on the LIPM (every dT = 0.1 s), so
    the samples cover every phase of the gait and a warm-started solver, as in use.

    Returns one dict per (solver, N): solver, horizon_steps, num_solves, solve_median_ms,
    solve_p99_ms, wall_median_ms, wall_p99_ms, iterations_median.
    """
    schedule = GaitSchedule(GaitConfig(num_steps=num_steps))
    rows = []
    for solver in solvers:
        for n in horizons:
            mpc = LipmMpc(
                MpcConfig(com_height=com_height, horizon_steps=n, solver=solver), schedule
            )
            solve, wall, iters = [], [], []
            for _ in range(repeats):
                result = simulate_closed_loop(mpc, np.zeros(3))
                solve += [p.solve_time for p in result.plans]
                wall += [p.wall_time for p in result.plans]
                iters += [p.iterations for p in result.plans]
            rows.append(
                {
                    "solver": solver,
                    "horizon_steps": n,
                    "num_solves": len(solve),
                    "solve_median_ms": 1e3 * float(np.median(solve)),
                    "solve_p99_ms": 1e3 * float(np.percentile(solve, 99)),
                    "wall_median_ms": 1e3 * float(np.median(wall)),
                    "wall_p99_ms": 1e3 * float(np.percentile(wall, 99)),
                    "iterations_median": float(np.median(iters)),
                }
            )
    return rows


if __name__ == "__main__":
    for row in bench_lipm_mpc():
        print(
            f"{row['solver']:>8} N={row['horizon_steps']:>3}: solve median "
            f"{row['solve_median_ms']:.3f} ms, p99 {row['solve_p99_ms']:.3f} ms; plan() wall "
            f"median {row['wall_median_ms']:.3f} ms, p99 {row['wall_p99_ms']:.3f} ms "
            f"({row['num_solves']} solves, {row['iterations_median']:.0f} iterations)"
        )
