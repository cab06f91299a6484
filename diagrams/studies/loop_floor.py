"""How fast the loop could be at all (issue 12, 3x real time): the closed loop beside the same
run with the tick's work taken out, in one process, interleaved.

    python diagrams/studies/loop_floor.py [--scenario studies/zmp_walking_daqp] [--seconds 3]
        [--rounds 5]

The closed loop runs once first for its log (the torques the controller held at each tick);
then each round runs, in a rotated order, the scenario's first `seconds` as:

- closed loop: the diagram as built (bench.loop.loop_breakdown);
- replayed tick: the same diagram, every system, logger and the run monitor in it, but the
  controller's tick replaced by one that writes the closed loop's next torques into its state
  (no evaluation, no QP): what the loop costs around a tick of zero cost;
- replayed tick, no loggers: the same, every logger sampling once (bench.loop's loggers="none");
- plant + Python hold: the plant alone with a Python LeafSystem that holds the replayed
  torques in its one state group (a controller that does nothing: one Python update a tick);
- plant + Python hold, foot wrench inside: the same hold also measures the foot wrench in its
  update (FootWrenchSensor.measure on the plant's contact results, into a second state group):
  one Python system a tick doing the sensor's work, as a single-system controller would;
- plant + Python hold + sensor: the hold and the FootWrenchSensor beside it (two Python
  systems a tick, as the diagram has them);
- bare plant: the plant alone, the torques from a C++ TrajectorySource (bench.tick
  .bare_plant_step: no Python in the loop).

The replays hold the closed loop's torques tick by tick, so the plant solves the same contact
problems (the replayed tick's run is checked against the closed loop's state log: printed).
Prints the medians over rounds of the CPU time per plant step [us] (this process's: the machine
is shared), the pieces bench.loop.LoopProfiler times in the diagram's runs, the wall clock's
real-time factor, and what 3x real time (333 us a step) leaves for the tick.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import os
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem

from drake_biped.bench.loop import closed_loop_run, loop_breakdown
from drake_biped.bench.tick import bare_plant_step
from drake_biped.plant import add_simulation_plant
from drake_biped.scenario import load_scenario
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor
from drake_biped.systems.qp_controller import QpController

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = (
    "closed loop",
    "replayed tick",
    "replayed tick, no loggers",
    "plant + Python hold",
    "plant + Python hold, foot wrench inside",
    "plant + Python hold + sensor",
    "bare plant",
)
_SUCCEEDED = EventStatus.Succeeded()


def closed_loop(scenario, seconds: float):
    """The closed loop's first `seconds`: its log."""
    return closed_loop_run(scenario, seconds)[2]


class _Replay:
    """The torques of `log` by tick: the initialization's, then at tick k the next one's."""

    def __init__(self, log, period: float):
        self.u, self.t0, self.period = np.asarray(log.u), float(log.t[0]), period

    def next(self, t: float) -> np.ndarray:
        k = round((t - self.t0) / self.period) + 1
        return self.u[min(k, len(self.u) - 1)]


@contextlib.contextmanager
def replayed_tick(replay: _Replay):
    """While active, QpController's tick writes the replayed torques and does nothing else."""
    original = QpController.__dict__["_tick"]

    def tick(self, context, discrete_state):
        x = discrete_state.get_mutable_value(0)  # (its one group)
        first = not getattr(self, "_replayed", False)
        self._replayed = True
        x[self.block("actuation")] = replay.u[0] if first else replay.next(context.get_time())
        return _SUCCEEDED

    QpController._tick = tick
    try:
        yield
    finally:
        QpController._tick = original


class _Hold(LeafSystem):
    """A controller that does nothing: the replayed torques held in one state group; with a
    `sensor` (a FootWrenchSensor of the plant, not in the diagram) it also measures the foot
    wrench in its update, from its own contact_results and robot_state inputs."""

    def __init__(self, replay: _Replay, period: float, sensor=None, nx: int = 0):
        super().__init__()
        self._replay, self._sensor = replay, sensor
        self._u = self.DeclareDiscreteState(replay.u[0].copy())
        self.DeclareStateOutputPort("actuation", self._u)
        if sensor is not None:
            contacts = sensor.GetInputPort("contact_results").Allocate()
            self._contacts = self.DeclareAbstractInputPort("contact_results", contacts)
            self._state = self.DeclareVectorInputPort("robot_state", nx)
            self._wrench = self.DeclareDiscreteState(7)  # foot_wrench, other_contacts
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._tick)

    def _tick(self, context, discrete_state):
        discrete_state.set_value(0, self._replay.next(context.get_time()))
        if self._sensor is not None:
            results = self._contacts.EvalAbstract(context).get_value()
            state = functools.partial(self._state.Eval, context)
            wrench, others = self._sensor.measure(results, state)
            discrete_state.set_value(self._wrench, wrench + [float(others)])
        return _SUCCEEDED


def hold_diagram(scenario, log, replay: _Replay, sensor: str = "none"):
    """(simulator initialized at the log's first state, the hold, the system measuring the foot
    wrench: the hold, a FootWrenchSensor or None) of the plant with a Python hold (`sensor`:
    "none", "inside" the hold, or "beside" it: a FootWrenchSensor system)."""
    builder = DiagramBuilder()
    plant, _, _ = add_simulation_plant(builder, scenario.model, scenario.plant_config)
    period = scenario.controller.period
    inside = FootWrenchSensor(plant, period) if sensor == "inside" else None
    nx = plant.num_positions() + plant.num_velocities()
    hold = builder.AddSystem(_Hold(replay, period, inside, nx))
    builder.Connect(hold.get_output_port(), plant.get_actuation_input_port())
    measuring = hold if inside is not None else None
    if sensor == "beside":
        measuring = builder.AddSystem(FootWrenchSensor(plant, period))
    if measuring is not None:
        contacts = plant.get_contact_results_output_port()
        builder.Connect(contacts, measuring.GetInputPort("contact_results"))
        builder.Connect(plant.get_state_output_port(), measuring.GetInputPort("robot_state"))
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    context.SetTime(float(log.t[0]))
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, log.q[0])
    plant.SetVelocities(plant_context, log.v[0])
    simulator.Initialize()
    return simulator, hold, measuring


def plant_with_hold(
    scenario, log, replay: _Replay, seconds: float, sensor: str = "none"
) -> tuple[float, float]:
    """CPU us per plant step and the real-time factor of hold_diagram's run for `seconds`."""
    simulator, _, _ = hold_diagram(scenario, log, replay, sensor)
    cpu, wall = time.process_time(), time.perf_counter()
    simulator.AdvanceTo(float(log.t[0]) + seconds)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    steps = round(seconds / scenario.plant_config.time_step)
    return 1e6 * cpu / steps, seconds / wall


PIECES = ("tick_per_step_us", "foot wrench sensor [us/step]", "planner outputs [us/step]",
          "planner re-plan [us/step]", "run monitor [us/step]", "unattributed_us")  # fmt: skip


def _cells(row: dict | None, cpu: float = np.nan, rtf: float = np.nan) -> list[float]:
    """[CPU per step, real-time factor, *PIECES] of a loop_breakdown row (else NaN pieces)."""
    if row is None:
        return [cpu, rtf] + [np.nan] * len(PIECES)
    return [row["per_step_us"], row["real_time_factor"]] + [row.get(k, np.nan) for k in PIECES]


def measure(scenario, seconds: float, rounds: int) -> dict:
    log = closed_loop(scenario, seconds)
    replay = _Replay(log, scenario.controller.period)
    with replayed_tick(replay):  # the replayed run's state against the closed loop's
        replayed = closed_loop(scenario, seconds)
    n = min(len(log.q), len(replayed.q))
    same = np.array_equal(log.q[:n], replayed.q[:n]) and np.array_equal(log.v[:n], replayed.v[:n])
    gap = float(np.max(np.abs(log.q[:n] - replayed.q[:n])))
    rows = {name: [] for name in CONFIGS}
    loads = []
    for k in range(rounds):
        for name in CONFIGS[k % len(CONFIGS) :] + CONFIGS[: k % len(CONFIGS)]:
            loads.append(os.getloadavg()[0])
            if name == "closed loop":
                row = loop_breakdown(scenario, seconds, bare=False)
                rows[name].append(_cells(row))
            elif name.startswith("replayed tick"):
                loggers = "none" if name.endswith("no loggers") else "all"
                with replayed_tick(replay):
                    row = loop_breakdown(scenario, seconds, loggers=loggers, bare=False)
                rows[name].append(_cells(row))
            elif name.startswith("plant + Python hold"):
                sensor = {"inside": "inside", "sensor": "beside"}.get(name.split()[-1], "none")
                cells = _cells(None, *plant_with_hold(scenario, log, replay, seconds, sensor))
                rows[name].append(cells)
            else:
                wall = bare_plant_step(scenario, log, seconds)
                cpu = bare_plant_step(scenario, log, seconds, time.process_time)
                rows[name].append(_cells(None, cpu, 1e3 / wall))
            print(f"round {k} {name}: {rows[name][-1]}", file=sys.stderr, flush=True)
    return {"rows": rows, "loads": loads, "same_state": same, "max_q_gap": gap}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="studies/zmp_walking_daqp")
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    scenario = load_scenario(ROOT / "diagrams" / f"{args.scenario}.yaml")
    result = measure(scenario, args.seconds, args.rounds)
    loads = result["loads"]
    print(
        f"{args.scenario}, {args.seconds:g} s, {args.rounds} rounds, 1-minute load average "
        f"{min(loads):.1f} to {max(loads):.1f}; the replayed tick's run against the closed "
        f"loop's: {'the same state bits' if result['same_state'] else 'differs'} (largest q "
        f"difference {result['max_q_gap']:.1e}); medians over rounds\n"
    )
    pieces = ("tick", "foot wrench", "planner outputs", "re-plan", "monitor", "unattributed")
    header = ("configuration", "CPU us per plant step", "real-time factor (wall)", *pieces)
    print("| " + " | ".join(header) + " |\n|" + "---|" * len(header))
    medians = {}
    for name, values in result["rows"].items():
        cpu, rtf, *rest = np.median(np.array(values), axis=0)
        medians[name] = cpu
        cells = [f"{cpu:.0f}", f"{rtf:.2f}", *(f"{v:.0f}" for v in rest)]
        print("| " + " | ".join([name, *cells]).replace("nan", "-") + " |")
    around = medians["replayed tick"]
    print(
        f"\n3x real time is 333 CPU us a step; the loop around a tick of zero cost takes "
        f"{around:.0f} ({around / 333:.2f}x of it), leaving {333 - around:.0f} us for the tick."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
