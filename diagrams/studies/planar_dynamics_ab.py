"""RobotModel.evaluate with the compiled planar kernel (control/planar_dynamics.py) against
Drake's calls, A/B in one process, interleaved; and the kernel's first-call compile time.

    python diagrams/studies/planar_dynamics_ab.py [--rounds 7] [--calls 3000] [--compile]

Per model (AMBER 3, the human-scale twin) and round: `--calls` evaluations of each path on
random states (the same for both), the two paths alternating round by round; prints the median
over rounds of each round's mean [us] with the load average, and the largest difference of
each snapshot term between the paths (relative to the term's largest entry). --compile: a
fresh interpreter with an empty numba cache ($NUMBA_CACHE_DIR) builds a compiled RobotModel
(the kernel compiles), then a second one loads it from that cache.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from drake_biped.control.robot_model import RobotModel
from drake_biped.plant import DEFAULT_MODEL

MODELS = {"amber3": DEFAULT_MODEL, "amber3_human": DEFAULT_MODEL.replace("amber3", "amber3_human")}
TERMS = ("M", "bias", "com", "J_com", "com_Jdot_v", "J_soles", "Jdot_v_soles")
_BUILD = """
import time
t = time.perf_counter()
from drake_biped.control.robot_model import RobotModel
from drake_biped.plant import DEFAULT_MODEL
t_import = time.perf_counter()
robot = RobotModel(DEFAULT_MODEL, compiled=True)
assert robot.kernel is not None
t_built = time.perf_counter()
print(f"import {t_import - t:.2f} s, RobotModel(compiled=True) {t_built - t_import:.2f} s")
"""


def _states(robot: RobotModel, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    nq = robot.indices.nq
    return [
        np.concatenate([rng.uniform(-1.0, 1.0, nq), rng.normal(0.0, 1.0, robot.nv)])
        for _ in range(count)
    ]


def _mean_time(evaluate, states) -> float:
    start = time.perf_counter()
    for state in states:
        evaluate(state)
    return (time.perf_counter() - start) / len(states)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--calls", type=int, default=3000)
    parser.add_argument("--compile", action="store_true")
    args = parser.parse_args(argv)
    loads = [os.getloadavg()[0]]
    print("| model | Drake's calls [us] | compiled [us] | largest difference |")
    print("|---|---|---|---|")
    for name, model in MODELS.items():
        robot = RobotModel(model, compiled=True)
        states = _states(robot, args.calls)
        paths = {"drake": robot._evaluate_plant, "compiled": robot.evaluate}
        times = {path: [] for path in paths}
        for k in range(args.rounds):
            for path in paths if k % 2 == 0 else reversed(list(paths)):
                times[path].append(_mean_time(paths[path], states))
            loads.append(os.getloadavg()[0])
        worst = 0.0
        for state in states[:200]:
            a, b = robot.evaluate(state), robot._evaluate_plant(state)
            for term in TERMS:
                x, y = getattr(a, term), getattr(b, term)
                worst = max(worst, np.abs(x - y).max() / max(1.0, np.abs(y).max()))
        drake, compiled = (1e6 * float(np.median(times[p])) for p in paths)
        print(f"| {name} | {drake:.1f} | {compiled:.1f} | {worst:.1e} |")
    print(f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}")
    if args.compile:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            for label in ("empty cache (compiles)", "that cache (loads)"):
                out = subprocess.run(
                    [sys.executable, "-c", _BUILD], env=env, capture_output=True, text=True
                )
                print(f"{label}: {out.stdout.strip() or out.stderr.strip()[-300:]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
