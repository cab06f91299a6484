"""The first control tick's wall time in this (fresh) process, with the numba kernels warmed up
when the controller is built (compiled.warm_up, shipped) or, with --no-warm-up, left to compile
or load on their first call.

    python diagrams/studies/first_tick.py [--no-warm-up] [--scenario diagrams/zmp_walking.yaml]
        [--solver daqp]
    NUMBA_CACHE_DIR=$(mktemp -d) python diagrams/studies/first_tick.py ...  # an empty cache

Prints the diagram's build time, the initialization tick's (Simulator.Initialize) and the next
10 ticks'. Run each variant in its own process: a kernel, once compiled or loaded, stays.
"""

import dataclasses
import sys
import time
from pathlib import Path

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_biped import cli
from drake_biped.control import compiled
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-warm-up", action="store_true", help="no warm-up at the build")
    parser.add_argument("--scenario", type=Path, default=ROOT / "diagrams" / "zmp_walking.yaml")
    parser.add_argument("--solver", default="daqp", help="the controller's QP solver")
    args = parser.parse_args(argv)
    if args.no_warm_up:
        compiled.warm_up = lambda: []  # (DaqpCall's reference check still compiles its call)
    scenario = load_scenario(args.scenario)
    qp = dataclasses.replace(scenario.controller.qp, solver=args.solver)
    controller = dataclasses.replace(scenario.controller, qp=qp)
    scenario = dataclasses.replace(scenario, duration=0.011, controller=controller)
    t0 = time.perf_counter()
    built = build_diagram(scenario)
    t1 = time.perf_counter()
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    built.set_initial_state(simulator.get_mutable_context())
    t2 = time.perf_counter()
    simulator.Initialize()
    t3 = time.perf_counter()
    simulator.AdvanceTo(scenario.duration)
    t4 = time.perf_counter()
    mode = "no warm-up" if args.no_warm_up else "warm-up"
    print(
        f"{mode}: build {1e3 * (t1 - t0):.0f} ms, first tick {1e3 * (t3 - t2):.1f} ms, "
        f"next 10 ticks {1e3 * (t4 - t3):.1f} ms"
    )
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
