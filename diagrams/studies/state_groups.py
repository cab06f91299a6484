"""The QP controller's state layouts (issue 12 item 1: one discrete-state group instead of six):
the loop's cost per tick of each, measured. QpController keeps one group split by a C++
Demultiplexer (the third below); a group per port was kept before, as the cheaper of the first
two.

    python diagrams/studies/state_groups.py [--rounds 3] [--seconds 3] [--cpu]

Three toy LeafSystems with the controller's state layout (groups of the sizes of the human-
inspired controller's: actuation, diagnostics, warm start, output tracking, memory and its
extra outputs), each ticking every 1 ms and touching every group, every output logged each tick
as the diagram logs the controller's (LogVectorOutput at the control period):

- groups: one group per port, each a state output port (DeclareStateOutputPort: Drake serves
  it from the state, no Python per evaluation), as QpController did;
- one group: the whole state in one group, each port a Python calculation of a slice of it
  (what one group needs, since a state output port is a whole group);
- one group, C++ ports (QpController now): the whole state in one group and one state output
  port, split into the ports by a C++ Demultiplexer (no Python per evaluation either).

Prints the simulation's wall time per tick [us] of each, alternating, per round (--cpu: this
process's CPU time instead, on a shared machine).
"""

import argparse
import sys
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput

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


class OneGroupDemux(LeafSystem):
    """One group, one state output port; `ports` splits it (a C++ Demultiplexer)."""

    def __init__(self):
        super().__init__()
        starts = [sum(SIZES[:k]) for k in range(len(SIZES))]
        self._starts = starts
        self._state = self.DeclareDiscreteState(sum(SIZES))
        self.DeclareStateOutputPort("y", self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(PERIOD, 0.0, self._tick)

    def _tick(self, context, discrete_state):
        x = discrete_state.get_mutable_value(self._state)
        for start in self._starts:
            x[start] += 1.0
        return EventStatus.Succeeded()

    @staticmethod
    def ports(system, builder):
        demux = builder.AddSystem(Demultiplexer(list(SIZES)))
        builder.Connect(system.get_output_port(0), demux.get_input_port())
        return [demux.get_output_port(k) for k in range(len(SIZES))]


VARIANTS = {
    "a group per port": Groups,
    "one group, Python ports": OneGroup,
    "one group, C++ demultiplexer": OneGroupDemux,
}


def per_tick_us(system_class, seconds: float, clock=time.perf_counter) -> float:
    builder = DiagramBuilder()
    system = builder.AddSystem(system_class())
    if hasattr(system_class, "ports"):
        ports = system_class.ports(system, builder)
    else:
        ports = [system.get_output_port(k) for k in range(len(SIZES))]
    for port in ports:
        LogVectorOutput(port, builder, PERIOD)
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = clock()
    simulator.AdvanceTo(seconds)
    return 1e6 * (clock() - start) / round(seconds / PERIOD)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--cpu", action="store_true", help="CPU time, not wall time")
    args = parser.parse_args(argv)
    clock = time.process_time if args.cpu else time.perf_counter
    names = list(VARIANTS)
    print("| round | " + " | ".join(f"{name} [us / tick]" for name in names) + " |")
    print("|---|" + "---|" * len(names))
    for k in range(args.rounds):
        order = names[k % len(names) :] + names[: k % len(names)]
        times = {name: per_tick_us(VARIANTS[name], args.seconds, clock) for name in order}
        print(f"| {k} | " + " | ".join(f"{times[n]:.1f}" for n in names) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
