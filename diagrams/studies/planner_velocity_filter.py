"""How far from the robot's true COM velocity the separate planner re-plans, with and without its
COM velocity filter (systems/lipm_mpc_planner.ComVelocityFilter), under joint-velocity noise.

    nice -n 10 python diagrams/studies/planner_velocity_filter.py [--noise 0.05] [--seeds 0 1 2]
        [--duration 8] [--tau 0.05] [--cost ROUNDS]

The ZMP walk cut to 4 steps (as diagrams/studies/faults.py), its faults block set to the noise
(and seed); for each planner (the reading, the LIPM observer, the plain low-pass, both with time
constant --tau), the first --duration s: at every re-plan the velocity the plan starts from
against the plant's true COM velocity at that instant, and at every control tick (the filters
only) the filter's estimate against it. Printed: RMS and largest error of each, and whether the
walk stood for the whole duration (a fall ends the run early: its errors are up to the fall).

--cost ROUNDS instead: the filter's price, the fault-free walk's first 2 s simulated with the
reading and with the observer in turn (the order alternating each round, one process, after an
untimed round), the
median wall time of each and their difference per control tick (within the run-to-run noise
here), and the filter's step itself timed at every tick (its event's dispatch not included).
"""

import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_biped import cli
from drake_biped.diagram import build_diagram
from drake_biped.scenario import validate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from faults import fault_scenario  # noqa: E402

MODES = {"reading": None, "observer": True, "low-pass": False}  # name -> predict


def measure(seed: int, noise: float, duration: float, tau: float, predict: bool | None) -> dict:
    scenario = fault_scenario(
        "zmp", "noise", seed=seed, velocity_filter=None if predict is None else tau,
        predict=bool(predict),
    )  # fmt: skip
    faults = dataclasses.replace(scenario.faults, velocity_noise=noise)
    scenario = validate(dataclasses.replace(scenario, faults=faults, duration=duration), "study")
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    built.set_initial_state(root)
    plant, planner = built.plant, built.planner
    plant_context = plant.GetMyContextFromRoot(root)

    def true_velocity() -> float:
        return plant.CalcCenterOfMassTranslationalVelocityInWorld(plant_context)[0]

    replans, ticks = [], []
    solve = planner._solve

    def recording_solve(t, x0, guess, state):
        replans.append(x0[1] - true_velocity())
        solve(t, x0, guess, state)

    planner._solve = recording_solve
    if predict is not None:
        step = planner._filtered_velocity

        def recording_step(context):
            v = step(context)
            ticks.append(v - true_velocity())
            return v

        planner._filtered_velocity = recording_step
    fell_at, t = None, 0.0
    base_z = plant.GetJointByName("base").position_start() + 1  # the hip's height (run.py)
    while t < duration - 1e-9:
        t = min(t + 0.1, duration)
        simulator.AdvanceTo(t)
        if plant.GetPositions(plant_context)[base_z] < scenario.metrics.fall_hip_height:
            fell_at = t
            break

    def stats(errors):
        e = np.asarray(errors)
        return (float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e)))) if len(e) else None

    return {"fell_at": fell_at, "replan": stats(replans), "tick": stats(ticks)}


def cost(rounds: int, tau: float) -> None:
    walls: dict[str, list[float]] = {"reading": [], "observer": []}
    steps: list[float] = []
    for r in range(-1, rounds):  # round -1: both once, untimed (the process's first-run costs)
        for mode in list(walls)[:: 1 if r % 2 == 0 else -1]:
            tc = None if mode == "reading" else tau
            scenario = fault_scenario("zmp", "none", velocity_filter=tc)
            scenario = dataclasses.replace(scenario, duration=2.0)
            built = build_diagram(scenario)
            simulator = Simulator(built.diagram)
            ApplySimulatorConfig(scenario.simulator_config, simulator)
            built.set_initial_state(simulator.get_mutable_context())
            if tc is not None:  # the filter's step timed inside the loop, at every tick
                step = built.planner._filtered_velocity

                def timed(context, step=step):
                    t0 = time.perf_counter()
                    v = step(context)
                    steps.append(time.perf_counter() - t0)
                    return v

                built.planner._filtered_velocity = timed
            simulator.Initialize()
            start = time.perf_counter()
            simulator.AdvanceTo(scenario.duration)
            if r >= 0:
                walls[mode].append(time.perf_counter() - start)
    ticks = round(2.0 / 0.001)
    median = {mode: float(np.median(w)) for mode, w in walls.items()}
    print(
        f"2 s of walk, median of {rounds}: reading {median['reading']:.2f} s, observer "
        f"{median['observer']:.2f} s: {1e6 * (median['observer'] - median['reading']) / ticks:+.1f}"
        f" us per tick (load {os.getloadavg()[0]:.1f}); walls {walls}; the filter's step "
        f"itself: median {1e6 * np.median(steps):.1f} us, mean {1e6 * np.mean(steps):.1f} us"
    )


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", type=float, default=0.05, help="[rad/s]")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--duration", type=float, default=8.0, help="[s]")
    parser.add_argument("--tau", type=float, default=0.05, help="the filters' time constant [s]")
    parser.add_argument("--modes", nargs="+", choices=list(MODES), default=list(MODES))
    parser.add_argument("--cost", type=int, metavar="ROUNDS", help="the filter's time instead")
    args = parser.parse_args(argv)
    if args.cost:
        cost(args.cost, args.tau)
        return 0
    print("| planner | seed | stood | re-plan velocity error RMS / max [mm/s] | "
          "estimate error each tick RMS / max [mm/s] |")  # fmt: skip
    print("|---|---|---|---|---|")
    for mode in args.modes:
        for seed in args.seeds:
            r = measure(seed, args.noise, args.duration, args.tau, MODES[mode])
            stood = "yes" if r["fell_at"] is None else f"no (down by {r['fell_at']:.1f} s)"
            cells = [
                "-" if s is None else f"{1e3 * s[0]:.1f} / {1e3 * s[1]:.1f}"
                for s in (r["replan"], r["tick"])
            ]
            print(f"| {mode} | {seed} | {stood} | {cells[0]} | {cells[1]} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
