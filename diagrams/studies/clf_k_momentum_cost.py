"""What the centroidal momentum costs a tick: the snapshot's matrix (CentroidalMomentumMatrix,
from M and H the tick has already), the per-body sum (CentroidalMomentum, Drake's Jacobians),
the snapshot itself (RobotModel.evaluate, for scale) and the task's R lookup, back to back at
states on the set B gait's surface; median microseconds per call.

    python diagrams/studies/clf_k_momentum_cost.py [--calls N]

Timings on a shared machine are noisy: compare the rows of one run, not runs.
"""

import argparse
import sys
import time

import numpy as np

from drake_biped import cli
from drake_biped.control.angular_momentum import CentroidalMomentum, CentroidalMomentumMatrix
from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.control.robot_model import RobotModel
from drake_biped.tasks.human_walking import HumanWalking, HumanWalkingTask, load_task_gait

MODEL = "package://drake_biped/amber3_human.urdf"


def median_us(call, states, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        for x in states:
            start = time.perf_counter()
            call(x)
            times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=2000, help="calls per row")
    args = parser.parse_args(argv)
    robot = RobotModel(MODEL)
    task = HumanWalkingTask(load_task_gait(HumanWalking(), MODEL))
    task.build(robot, ClfQpConfig(min_normal_force=20.0), 0.001)
    states = []
    for fraction in np.linspace(0.05, 0.95, 20):
        s = task.human.surface_state(
            fraction * task.gait.step_time, task.params.v_hip, "left", task.params
        )
        states.append(np.concatenate([s.q, s.v]))
    snaps = [robot.evaluate(x) for x in states]
    repeats = max(1, args.calls // len(states))
    matrix, per_body = CentroidalMomentumMatrix(robot), CentroidalMomentum(robot)
    phase = {id(s): task.phase(s, "left") for s in snaps}
    rows = (
        ("CentroidalMomentumMatrix.evaluate(snapshot)", matrix.evaluate, snaps),
        ("CentroidalMomentum.evaluate(state), per body", per_body.evaluate, states),
        ("HumanWalkingTask.desired_momentum (R, R_dot, k)", lambda s: task.desired_momentum(
            s, "left", phase[id(s)]), snaps),
        ("RobotModel.evaluate(state), the snapshot", robot.evaluate, states),
    )  # fmt: skip
    print("| computation | median per call [us] |\n|---|---|")
    for label, call, inputs in rows:
        print(f"| {label} | {median_us(call, inputs, repeats):.1f} |")


if __name__ == "__main__":
    sys.exit(cli.run(main, sys.argv[1:]))
