"""The unified QP's assembly with its MPC block re-planned on the sample grid (UnifiedQp on_grid)
against the default, A/B inside one process, interleaved: UnifiedQp.assemble on fixed inputs
(AMBER 3 standing, double support) at the 99 off-grid ticks of one MPC sample, the two QPs
alternating round by round, and the option's own pieces alone (the compiled grid_maps, the
first sample's duration, the bounds). Prints medians and 10th percentiles [us] and the load.

    nice -n 10 .venv/bin/python diagrams/studies/unified_grid_ab.py [--rounds 40] [--solver daqp]
"""

import argparse
import os
import sys
import time

import numpy as np

from drake_biped.control import compiled, compiled_unified
from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.unified_qp import UnifiedQp
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc_problem import MpcConfig, grid_first_sample
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.pose import standing_pose

H = 0.001  # control period [s]


def _us(values) -> str:
    v = 1e6 * np.asarray(values)
    return f"median {np.median(v):6.1f}  p10 {np.percentile(v, 10):6.1f} us"


def _timed(f, n: int) -> list[float]:
    out = []
    for _ in range(n):
        start = time.perf_counter()
        f()
        out.append(time.perf_counter() - start)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument("--solver", default="daqp")
    args = parser.parse_args(argv)
    compiled.warm_up()
    robot = RobotModel(DEFAULT_MODEL)
    q = standing_pose(robot.plant, 0.83, 0.0)
    snap = robot.evaluate(np.concatenate([q, np.zeros(robot.nv)]))
    gait = GaitConfig(num_steps=4, zmp_back=-0.035, zmp_front=0.135)
    feet = snap.soles["left"].pose[0], snap.soles["right"].pose[0]
    schedule = GaitSchedule(gait, *feet)
    mpc = MpcConfig(com_height=float(snap.com[1]))
    clf = ClfQpConfig(zmp_back=-0.035, zmp_front=0.135, torque_limit=30.0, solver=args.solver)
    builder = OutputBuilder(robot, snap).com_z((snap.com[1], 0.0, 0.0))
    problem = ClfProblem(BOTH, builder.torso_pitch((0.0, 0.0, 0.0)).build())
    qps = {
        "default": UnifiedQp(clf, robot.B, mpc, schedule, H),
        "on the grid": UnifiedQp(clf, robot.B, mpc, schedule, H, on_grid=True),
    }
    zmp = float(snap.com[0])
    ticks = 0.3 + H * np.arange(1, 100)  # one sample's off-grid ticks
    times = {name: [] for name in qps}
    loads = [os.getloadavg()[0]]
    for k in range(args.rounds):
        for name in tuple(qps) if k % 2 == 0 else tuple(reversed(qps)):
            qp = qps[name]
            for t in ticks:
                start = time.perf_counter()
                qp.assemble(snap, problem, float(t), zmp)
                times[name].append(time.perf_counter() - start)
    loads.append(os.getloadavg()[0])
    skip = 2 * len(ticks)  # the first rounds warm the caches
    for name, values in times.items():
        print(f"UnifiedQp.assemble, {name:>12}: {_us(values[skip:])}")
    qp = qps["on the grid"]
    cfg = qp.mpc_config

    def grid_maps():  # as UnifiedQp.assemble calls it, 37 ms before a grid point
        compiled_unified.grid_maps(0.037, *qp._grid_args[BOTH])

    pieces = {
        "grid_maps": grid_maps,
        "grid_first_sample": lambda: grid_first_sample(0.363, cfg.dt, 0.5 * H),
        "_Horizon.grid_bounds": lambda: qp._horizon.grid_bounds(0.363, 0.3, True),
    }
    for name, f in pieces.items():
        print(f"{name:>30}: {_us(_timed(f, 3000)[300:])}")
    print(f"1-minute load average {min(loads):.1f} to {max(loads):.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
