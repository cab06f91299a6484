"""Why the QP controller keeps one discrete-state group per output port (issue 12 item 1 asked
for one group instead of six): the loop's cost per tick of both layouts, measured.

    python diagrams/studies/state_groups.py [--rounds 3] [--seconds 3]

Two toy LeafSystems with the controller's state layout (groups of the sizes of the human-
inspired controller's: actuation, diagnostics, warm start, output tracking, memory and its
extra outputs), each ticking every 1 ms and touching every group, every output logged each tick
as the diagram logs the controller's (LogVectorOutput at the control period):

- groups: one group per port, each a state output port (DeclareStateOutputPort: Drake serves
  it from the state, no Python per evaluation), as QpController does;
- one group: the whole state in one group, each port a Python calculation of a slice of it
  (what one group needs, since a state output port is a whole group).

Prints the simulation's wall time per tick [us] of each, alternating, per round.
"""

import argparse
import sys
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

# u, diagnostics, warm start, output_tracking, memory, the human task's six extra outputs
SIZES = (6, 10, 7, 18, 4, 1, 4, 18, 3, 2, 2)
PERIOD = 0.001


class Groups(LeafSystem):
    def __init__(self):
        super().__init__()
        self._groups = [self.DeclareDiscreteState(n) for n in SIZES]
        for k, index in enumerate(self._groups):
            self.DeclareStateOutputPort(f"y{k}", index)
        self.DeclarePeriodicDiscreteUpdateEvent(PERIOD, 0.0, self._tick)

    def _tick(self, context, discrete_state):
        for index in self._groups:
            discrete_state.get_mutable_value(index)[0] += 1.0
        return EventStatus.Succeeded()


class OneGroup(LeafSystem):
    def __init__(self):
        super().__init__()
        starts = [sum(SIZES[:k]) for k in range(len(SIZES))]
        self._slices = [slice(s, s + n) for s, n in zip(starts, SIZES, strict=True)]
        self._state = self.DeclareDiscreteState(sum(SIZES))
        for k, block in enumerate(self._slices):
            self.DeclareVectorOutputPort(
                f"y{k}",
                SIZES[k],
                lambda context, out, block=block: out.SetFromVector(
                    context.get_discrete_state(self._state).value()[block]
                ),
                prerequisites_of_calc={self.xd_ticket()},
            )
        self.DeclarePeriodicDiscreteUpdateEvent(PERIOD, 0.0, self._tick)

    def _tick(self, context, discrete_state):
        x = discrete_state.get_mutable_value(self._state)
        for block in self._slices:
            x[block.start] += 1.0
        return EventStatus.Succeeded()


def per_tick_us(system_class, seconds: float) -> float:
    builder = DiagramBuilder()
    system = builder.AddSystem(system_class())
    for k in range(len(SIZES)):
        LogVectorOutput(system.get_output_port(k), builder, PERIOD)
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(seconds)
    return 1e6 * (time.perf_counter() - start) / round(seconds / PERIOD)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args(argv)
    print("| round | a group per port [us / tick] | one group, Python ports [us / tick] |")
    print("|---|---|---|")
    for k in range(args.rounds):
        order = (Groups, OneGroup) if k % 2 == 0 else (OneGroup, Groups)
        times = {cls: per_tick_us(cls, args.seconds) for cls in order}
        print(f"| {k} | {times[Groups]:.1f} | {times[OneGroup]:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
