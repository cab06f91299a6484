"""LIPM-only studies behind README numbers (no robot: seconds to a minute each).

    python diagrams/studies/lipm_studies.py mpc_cost        # eq. (36) vs the source's cost
    python diagrams/studies/lipm_studies.py synthesis_zmp   # the synthesis ZMP's lead, 1 kHz

mpc_cost: the 10-step closed loop of apps/plan_lipm.py (z0 = 0.653 m) with eq. (36) and with
COM_replan.m's cost, without and with the terminal constraints, and each against Drake's
ZmpPlanner (zmp_planner_check.py).
synthesis_zmp: the unified QP's MPC alone on the LIPM, re-planned every 1 ms, the LIPM advanced
with the acceleration omega^2 (x_c - x_z) of the synthesis ZMP x_z = x_z0 + lead U_0 (lead 0:
current, h: next_tick, dT: first_sample, 1 s: source with x_z0 = x_c), over a 3-step walk;
prints when the MPC first becomes infeasible, if it does (about 20 s of CPU per case).
"""

import sys

import numpy as np

from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm import lipm_state_at
from drake_biped.planning.lipm_mpc import (
    InfeasiblePlanError,
    LipmMpc,
    MpcConfig,
    simulate_closed_loop,
)
from drake_biped.planning.zmp_planner_check import compare_with_zmp_planner

Z0 = 0.653  # the walking robot's COM height [m] (apps/plan_lipm.py)


def mpc_cost() -> None:
    schedule = GaitSchedule(GaitConfig())
    for cost in ("eq36", "source"):
        for terminal in (False, True):
            cfg = MpcConfig(com_height=Z0, cost=cost, terminal_constraints=terminal)
            result = simulate_closed_loop(LipmMpc(cfg, schedule), np.zeros(3))
            m = result.metrics(schedule)
            check = compare_with_zmp_planner(result, schedule, Z0)
            print(
                f"cost {cost:6s} terminal {terminal!s:5s}: ZMP violation "
                f"{m['zmp_bound_violation_m']:.1e} m, closest approach "
                f"{m['min_zmp_margin_m']:.4f} m, first advance "
                f"{m['com_advance_per_step_m'][0]:.4f} m, final COM error "
                f"{m['final_com_error_m'] * 1e3:.1f} mm; vs ZmpPlanner: COM "
                f"{check.max_com_difference * 1e3:.1f} mm, ZMP "
                f"{check.max_zmp_difference * 1e3:.1f} mm"
            )


def synthesis_zmp() -> None:
    schedule = GaitSchedule(GaitConfig(num_steps=3, zmp_back=-0.035, zmp_front=0.135))
    h = 0.001
    for terminal in (False, True):
        mpc = LipmMpc(MpcConfig(com_height=0.65, terminal_constraints=terminal), schedule)
        for name, lead in (
            ("current", 0.0),
            ("next_tick", h),
            ("first_sample", mpc.config.dt),
            ("source", 1.0),
        ):
            x_c, v_c, x_z0, U = 0.0, 0.0, 0.0, None
            outcome = "walks to the end"
            for k in range(int((schedule.end_time + 2) / h)):
                if name == "source":
                    x_z0 = x_c  # the source's MPC starts from a ZMP at the COM
                try:
                    plan = mpc.plan(k * h, np.array([x_c, v_c, x_z0]), U)
                except InfeasiblePlanError as e:
                    outcome = f"infeasible at t = {e.t0:.3f} s"
                    break
                U = plan.U
                x_z = x_z0 + lead * U[0]
                x_c, v_c, _ = lipm_state_at(np.array([x_c, v_c, x_z]), 0.0, h, mpc.config.omega)
                x_z0 += h * U[0]
            print(f"terminal {terminal!s:5s} {name:12s}: {outcome}", flush=True)


if __name__ == "__main__":
    {"mpc_cost": mpc_cost, "synthesis_zmp": synthesis_zmp}[sys.argv[1]]()
