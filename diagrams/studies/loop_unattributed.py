"""Where the closed loop's unattributed time goes (issue 12): the bare plant with the diagram's
pieces added one at a time, A/B in one process.

The bare plant (drake_biped/bench/tick.replay_plant: the scenario's plant with the closed
loop's torques replayed from a TrajectorySource, no Python in the loop) is built once per
configuration with one piece added, and every configuration replays the same torques from the
same state: the plant's own work is the same in each (no piece changes the simulated state;
tests/test_loop_unattributed.py checks it), so a configuration's extra CPU time per plant step
over the bare plant is what its piece costs, all included (its Python, the calls into it, event
dispatch, the caches it evicts from the plant's step). The configurations run interleaved,
round by round in a rotated order; the report is the median over rounds of each one's CPU per
step and of its paired difference with the bare plant of the same round (this process's CPU
time: the machine is shared).

    python diagrams/studies/loop_unattributed.py [--scenario studies/zmp_walking_daqp]
        [--seconds 2] [--rounds 7] [--only bare "COM sensor" ...] [--probe | --gc]

The pieces (CONFIGS): the plant's outputs evaluated from a Python monitor (contact results,
state, the body poses the COM sensor reads) against a no-op monitor; a zero applied spatial
force connected; C++ periodic systems (zero-order holds, loggers) by count; trivial Python
systems (a no-op discrete update, one reading the state, an output evaluated by a C++ logger);
a shell with QpController's one discrete state group, its state output port and the C++
Demultiplexer the loggers read, that writes the group as the tick does (the dispatch outside
TickProfiler's "tick"); a Python update that sweeps a buffer
(the cold-cache effect on the plant's step: its own time is timed and subtracted); the real COM
and foot wrench sensors with their loggers; all the diagram's pieces at once (as they were when
the COM was logged in the loop); and the bench's ZMP walk's pieces as its diagram has them
today (`_bench`: the plan logged every re-plan) and as it had them at 5f93a78 (the references'
Python output for two loggers).

--probe times the plant's step itself (PlantStepProbe: a twin plant's contact solve on the
simulated plant's state and actuation, every step) in the closed loop and in the replays. The
replay is the closed loop's trajectory to the bit (the torques are held as the controller holds
them), so the twin solves the same contact problems in both.

Measured (2026-12-16, commit 0204514, shared machine at load 4-5, zmp_walking_daqp, 2 s, CPU us
per step, medians; one run each of the default and of --probe): the C++ pieces cost at most
about 10 each (contact results read 8, body poses 11, a zero push connected, holds and loggers
by 1 or 8 within the noise); a Python system 9-10 beyond its callback's own time (the first;
about 3 each more), the controller shell 22 beyond its 11, the COM sensor 17 beyond its 18, the
foot wrench sensor 33 beyond its 46; all the pieces 172 (92 in Python). The plant's step: 89
alone, 219 in the closed loop (nominal_clf_qp: 97 and 222), 138 after a 1 MB cache sweep: the
closed loop's unattributed rest is mostly the plant's step slowed by the loop's working set
(about 130), then the calls into Python (about 10-30 per Python system); no C++ piece. Python's
garbage collector is not it (--gc: the closed loop with it on, off or frozen: within 5 %, no gain).
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import os
import time
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import (
    ConstantValueSource,
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    ZeroOrderHold,
)

from drake_biped.bench import loop
from drake_biped.bench.tick import replay_plant
from drake_biped.diagram import build_diagram
from drake_biped.plant import add_simulation_plant
from drake_biped.scenario import load_scenario
from drake_biped.systems.com_sensor import CenterOfMassSensor
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor
from drake_biped.systems.lipm_mpc_planner import plan_size
from drake_biped.tasks.zmp_tracking import PlannerConfig

ROOT = Path(__file__).resolve().parents[2]


class _NoOpUpdate(LeafSystem):
    """A periodic discrete update that does nothing (`read_state`: evaluates its input)."""

    def __init__(self, nx: int, period: float, read_state: bool):
        super().__init__()
        self._state = self.DeclareVectorInputPort("robot_state", nx)
        self.DeclareDiscreteState(1)
        self._read = read_state
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state):
        if self._read:
            self._state.Eval(context)
        return EventStatus.Succeeded()


class _ConstantOutput(LeafSystem):
    """A Python vector output port (a constant copied out), for a C++ logger to evaluate."""

    def __init__(self, size: int):
        super().__init__()
        self._value = np.zeros(size)
        self.DeclareVectorOutputPort("y", size, self._calc)

    def _calc(self, context, output):
        output.SetFromVector(self._value)


class _ControllerShell(LeafSystem):
    """QpController's one discrete state group (its blocks' `sizes` summed) and its state
    output port, updated every `period` by writing the group in place as its tick does (no
    QP)."""

    def __init__(self, nx: int, sizes: list[int], period: float):
        super().__init__()
        self._state = self.DeclareVectorInputPort("robot_state", nx)
        self._groups = [self.DeclareDiscreteState(sum(sizes))]
        self.DeclareStateOutputPort("state", self._groups[0])
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state):
        self._state.Eval(context)
        for index in self._groups:
            value = discrete_state.get_mutable_value(index)
            value[:] = value
        return EventStatus.Succeeded()


class _CacheSweep(LeafSystem):
    """A periodic update that reads a `megabytes` buffer (as the tick's working set would
    evict the plant's from cache); its own CPU time is kept in `seconds`."""

    def __init__(self, megabytes: float, period: float):
        super().__init__()
        self._buffer = np.ones(int(megabytes * 2**20 / 8))
        self.seconds = 0.0
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state):
        start = time.thread_time()
        self._buffer.sum()
        self.seconds += time.thread_time() - start
        return EventStatus.Succeeded()


@dataclasses.dataclass
class Bare:
    """The bare plant's diagram being built: add pieces to `builder`, then finish()."""

    builder: DiagramBuilder
    plant: object
    period: float
    sizes: list[int]  # QpController's state blocks: actuation, diagnostics, tracking, the rest
    monitor: str | None = None  # the plant output a Python monitor evaluates, or "none"
    sweeps: list = dataclasses.field(default_factory=list)

    @property
    def state(self):
        return self.plant.get_state_output_port()

    def log(self, port, count: int = 1):
        for _ in range(count):
            LogVectorOutput(port, self.builder, self.period)


def _zero_push(bare: Bare):
    push = ExternallyAppliedSpatialForce()
    push.body_index = bare.plant.GetBodyByName("torso").index()
    push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.zeros(3))
    source = bare.builder.AddSystem(ConstantValueSource(AbstractValue.Make([push])))
    bare.builder.Connect(
        source.get_output_port(), bare.plant.get_applied_spatial_force_input_port()
    )


def _zohs(count: int):
    def add(bare: Bare):
        for _ in range(count):
            zoh = bare.builder.AddSystem(ZeroOrderHold(bare.period, bare.state.size()))
            bare.builder.Connect(bare.state, zoh.get_input_port())

    return add


def _python_update(read_state: bool, count: int = 1, period: float | None = None):
    def add(bare: Bare):
        for _ in range(count):
            system = _NoOpUpdate(bare.state.size(), period or bare.period, read_state)
            system = bare.builder.AddSystem(system)
            bare.builder.Connect(bare.state, system.get_input_port())

    return add


def _python_output(bare: Bare):
    bare.log(bare.builder.AddSystem(_ConstantOutput(4)).get_output_port())


def _shell(bare: Bare):
    shell = bare.builder.AddSystem(_ControllerShell(bare.state.size(), bare.sizes, bare.period))
    bare.builder.Connect(bare.state, shell.get_input_port())
    # As the diagram: the state split by a C++ Demultiplexer (QpController.output_ports);
    # actuation, diagnostics and output_tracking are logged.
    split = bare.builder.AddSystem(Demultiplexer(bare.sizes))
    bare.builder.Connect(shell.get_output_port(), split.get_input_port())
    for k in range(3):
        bare.log(split.get_output_port(k))


def _cache_sweep(megabytes: float):
    def add(bare: Bare):
        bare.sweeps.append(bare.builder.AddSystem(_CacheSweep(megabytes, bare.period)))

    return add


def _com_sensor(bare: Bare):
    sensor = bare.builder.AddSystem(CenterOfMassSensor(bare.plant))
    bare.builder.Connect(bare.state, sensor.GetInputPort("robot_state"))
    bare.log(sensor.GetOutputPort("com"))


def _foot_wrench_sensor(bare: Bare):
    sensor = bare.builder.AddSystem(FootWrenchSensor(bare.plant, bare.period))
    bare.builder.Connect(
        bare.plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results")
    )
    bare.builder.Connect(bare.state, sensor.GetInputPort("robot_state"))
    bare.log(sensor.GetOutputPort("foot_wrench"))
    bare.log(sensor.GetOutputPort("other_contacts"))


def _monitor(output: str):
    def add(bare: Bare):
        bare.monitor = output

    return add


def _all(bare: Bare):
    """What the ZMP walk's diagram adds to the plant, the controller and planner as shells."""
    _com_sensor(bare)
    _foot_wrench_sensor(bare)
    _shell(bare)
    bare.log(bare.state)
    _python_update(True, 1)(bare)  # the planner's update
    bare.log(bare.builder.AddSystem(_ConstantOutput(4)).get_output_port(), 1)
    _monitor("state")(bare)


def _bench(bare: Bare):
    """What the bench's ZMP walk (apps/bench.py --ticks: zmp_walking, every signal logged)
    adds to the plant today (since 01611e1), the controller and planner as shells: the foot
    wrench sensor and its two loggers, the controller's state through its demultiplexer (three
    blocks logged), the state logger, the planner's re-plan (a Python update every
    replan_period reading the state; the COM sensor it reads, at re-plans only, left out), its
    plan logged by a C++ logger every replan_period (systems/plan_log.py; the plan's three
    state outputs joined in C++: a C++ source here; the controller's read of it, in C++, left
    out with the controller) and its failure count's logger (a value computed at re-plans: a
    C++ source here), the monitor reading the state. No references output in the loop."""
    planner = PlannerConfig()  # zmp_walking.yaml's horizon and replan period
    _foot_wrench_sensor(bare)
    _shell(bare)
    bare.log(bare.state)
    _python_update(True, 1, planner.replan_period)(bare)
    plan = bare.builder.AddSystem(ConstantVectorSource(np.zeros(plan_size(planner.horizon_steps))))
    LogVectorOutput(plan.get_output_port(), bare.builder, planner.replan_period)
    bare.log(bare.builder.AddSystem(ConstantVectorSource([0.0])).get_output_port())
    _monitor("state")(bare)


def _bench_5f93a78(bare: Bare):
    """_bench as the bench's diagram was at 5f93a78 (before 01611e1; README "Timing", the
    loop's sixth round): the planner's `references` (one Python output split in C++ for the
    two reference loggers, evaluated every step) in place of the plan's logger."""
    _foot_wrench_sensor(bare)
    _shell(bare)
    bare.log(bare.state)
    _python_update(True, 1, 0.1)(bare)
    references = bare.builder.AddSystem(_ConstantOutput(6)).get_output_port()
    split = bare.builder.AddSystem(Demultiplexer([3, 3]))
    bare.builder.Connect(references, split.get_input_port())
    bare.log(split.get_output_port(0))
    bare.log(split.get_output_port(1))
    bare.log(bare.builder.AddSystem(ConstantVectorSource([0.0])).get_output_port())
    _monitor("state")(bare)


# (label, what it adds to the bare plant)
CONFIGS = (
    ("bare", lambda bare: None),
    ("monitor: no-op", _monitor("none")),
    ("monitor: contact results", _monitor("contact_results")),
    ("monitor: state", _monitor("state")),
    ("monitor: body poses", _monitor("body_poses")),
    ("zero push connected", _zero_push),
    ("C++ zero-order hold x1", _zohs(1)),
    ("C++ zero-order hold x8", _zohs(8)),
    ("C++ state logger x1", lambda bare: bare.log(bare.state)),
    ("C++ state logger x8", lambda bare: bare.log(bare.state, 8)),
    ("py no-op update x1", _python_update(False)),
    ("py no-op update x4", _python_update(False, 4)),
    ("py update reads state", _python_update(True)),
    ("py output, C++ logger", _python_output),
    ("controller shell", _shell),
    ("cache sweep 1 MB", _cache_sweep(1.0)),
    ("cache sweep 4 MB", _cache_sweep(4.0)),
    ("COM sensor + logger", _com_sensor),
    ("foot wrench sensor + loggers", _foot_wrench_sensor),
    ("all pieces (shells)", _all),
    ("the bench's pieces (shells)", _bench),
    ("the bench's pieces at 5f93a78", _bench_5f93a78),
)


# --probe's configurations by default (beside the closed loop).
PROBED = ("bare", "cache sweep 1 MB", "all pieces (shells)", "the bench's pieces (shells)")


def closed_loop_log(scenario, seconds: float):
    """The closed loop's first `seconds`: its log (torques to replay) and its controller's
    state blocks' sizes (actuation, diagnostics, output_tracking, the rest of its one group)."""
    built, context, log = loop.closed_loop_run(scenario, seconds)
    controller = built.controller
    size = controller.GetMyContextFromRoot(context).get_discrete_state(0).size()
    blocks = [controller.block(name) for name in ("actuation", "diagnostics", "output_tracking")]
    if [b.start for b in blocks] != [0, blocks[0].stop, blocks[1].stop]:
        raise RuntimeError("the controller's logged blocks no longer lead its state in order")
    sizes = [b.stop - b.start for b in blocks]
    return log, sizes + [size - sum(sizes)]


def _monitor_callback(plant, context, output: str):
    from pydrake.systems.framework import EventStatus as Status

    own = plant.GetMyContextFromRoot(context)
    port = {
        "none": None,
        "contact_results": plant.get_contact_results_output_port(),
        "state": plant.get_state_output_port(),
        "body_poses": plant.get_body_poses_output_port(),
    }[output]
    if port is None:
        return lambda root: Status.Succeeded()

    def monitor(root):
        port.Eval(own)
        return Status.Succeeded()

    return monitor


def build(scenario, log, sizes, add):
    """The bare plant replaying `log`'s torques (bench/tick.replay_plant), with `add`(Bare)
    added: (simulator, plant, end time, Bare)."""
    bare = None

    def add_pieces(builder, plant):
        nonlocal bare
        bare = Bare(builder, plant, scenario.controller.period, sizes)
        add(bare)

    simulator, plant = replay_plant(scenario, log, log.t, add_pieces)
    if bare.monitor is not None:
        simulator.set_monitor(_monitor_callback(plant, simulator.get_context(), bare.monitor))
    simulator.Initialize()
    return simulator, plant, float(log.t[-1]), bare


# The Python callbacks timed (bench/loop.LoopProfiler): the real sensors' and this file's.
CALLBACKS = tuple(c for c in loop.CALLBACKS if c[0] in ("COM sensor", "foot wrench sensor")) + (
    ("python shells", __name__, "_NoOpUpdate", ("_update",)),
    ("python shells", __name__, "_ConstantOutput", ("_calc",)),
    ("python shells", __name__, "_ControllerShell", ("_update",)),
)


def run_config(scenario, log, sizes, add) -> tuple[float, float, np.ndarray]:
    """(CPU us per plant step, of which in the Python callbacks, the plant's final state) of
    one configuration's replay (a cache sweep's own time left out of both)."""
    with loop.LoopProfiler(CALLBACKS, time.thread_time) as python:
        simulator, plant, end, bare = build(scenario, log, sizes, add)
        start = time.process_time()
        simulator.AdvanceTo(end)
        seconds = time.process_time() - start - sum(sweep.seconds for sweep in bare.sweeps)
    steps = max(1, round((end - log.t[0]) / scenario.plant_config.time_step))
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(simulator.get_context()))
    return 1e6 * seconds / steps, 1e6 * sum(python.seconds.values()) / steps, x


def measure(scenario, seconds: float, rounds: int, configs=CONFIGS) -> dict:
    """{label: {cpu_us, delta_us (median of the paired differences with the bare plant),
    python_us (in the Python callbacks), rest_us (delta_us - python_us: the calls into
    Python, event dispatch, the C++ systems, the plant's step made slower), the rounds'
    values, same_state}} for every configuration; `configs` must start with bare."""
    log, sizes = closed_loop_log(scenario, seconds)
    values = {label: [] for label, _ in configs}
    python = {label: [] for label, _ in configs}
    states = {}
    for k in range(rounds):
        order = configs[k % len(configs) :] + configs[: k % len(configs)]
        for label, add in order:
            cpu, in_python, x = run_config(scenario, log, sizes, add)
            values[label].append(cpu)
            python[label].append(in_python)
            states.setdefault(label, x)
    bare = np.asarray(values[configs[0][0]])
    return {
        label: {
            "cpu_us": float(np.median(cpu)),
            "delta_us": float(np.median(np.asarray(cpu) - bare)),
            "python_us": float(np.median(python[label])),
            "rest_us": float(np.median(np.asarray(cpu) - bare - np.asarray(python[label]))),
            "rounds_us": [round(v, 1) for v in cpu],
            "same_state": bool(np.array_equal(states[label], states[configs[0][0]])),
        }
        for label, cpu in values.items()
    }


class PlantStepProbe:
    """A twin of the scenario's plant (its sampled output ports off: its contact results are
    computed from its context, by the contact solve of a discrete step) that a Simulator
    monitor sets, every plant step, to the simulated plant's state and actuation and times
    solving that step's contact problem (CPU): the plant's step cost with the caches as the
    loop around it leaves them."""

    def __init__(self, scenario):
        builder = DiagramBuilder()
        config = copy.copy(scenario.plant_config)  # a MultibodyPlantConfig (pybind)
        config.use_sampled_output_ports = False
        self.plant, _, _ = add_simulation_plant(builder, scenario.model, config)
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._own = self.plant.GetMyMutableContextFromRoot(self._context)
        self._actuation = self.plant.get_actuation_input_port()
        self._contacts = self.plant.get_contact_results_output_port()
        self.seconds, self.calls = 0.0, 0

    def monitor(self, plant, root, then=None):
        """A monitor callback probing `plant` in the diagram of `root` (`then`: a monitor
        called after, e.g. the run's)."""
        own = plant.GetMyContextFromRoot(root)
        actuation = plant.get_actuation_input_port()

        def probe(context):
            self.plant.SetPositionsAndVelocities(self._own, plant.GetPositionsAndVelocities(own))
            self._actuation.FixValue(self._own, actuation.Eval(own))
            start = time.thread_time()
            self._contacts.Eval(self._own)
            self.seconds += time.thread_time() - start
            self.calls += 1
            return then(context) if then is not None else EventStatus.Succeeded()

        return probe

    @property
    def step_us(self) -> float:
        return 1e6 * self.seconds / max(1, self.calls)


def probe_plant_step(scenario, log, sizes, seconds: float, rounds: int, configs) -> dict:
    """{closed loop, and each of `configs`: the probed plant step's CPU us, median over
    rounds}: the twin's step timed in the scenario's closed loop (the run monitor too) and in
    the bare plant's replay with each configuration's pieces, interleaved."""
    from drake_biped import run

    scenario = dataclasses.replace(scenario, duration=seconds)
    adds = {"closed loop": None} | dict(configs)
    values = {label: [] for label in adds}
    for k in range(rounds):
        labels = list(adds)
        for label in labels[k % len(labels) :] + labels[: k % len(labels)]:
            probe = PlantStepProbe(scenario)
            if adds[label] is None:
                built = build_diagram(scenario)
                simulator = Simulator(built.diagram)
                ApplySimulatorConfig(scenario.simulator_config, simulator)
                context = simulator.get_mutable_context()
                built.set_initial_state(context)
                then = run.RunMonitor(built, scenario.duration, progress=False)
                simulator.set_monitor(probe.monitor(built.plant, context, then))
                end = scenario.simulator_config.start_time + seconds
            else:
                simulator, plant, end, bare = build(scenario, log, sizes, adds[label])
                context = simulator.get_mutable_context()
                then = bare.monitor and _monitor_callback(plant, context, bare.monitor)
                simulator.set_monitor(probe.monitor(plant, context, then))
            simulator.AdvanceTo(end)
            values[label].append(probe.step_us)
    return {label: {"step_us": float(np.median(v)), "rounds_us": v} for label, v in values.items()}


KEYS = ("per_step_us", "tick_us", "unattributed_us")  # gc_ab's


def gc_ab(scenario, seconds: float, rounds: int) -> dict:
    """{gc on, off, frozen: the closed loop's CPU us per step, tick and unattributed rest
    (bench/loop.loop_breakdown, medians over rounds)}: Python's garbage collector A/B."""
    import gc

    modes = ("gc on", "gc off", "gc frozen")
    values = {mode: [] for mode in modes}
    for k in range(rounds):
        for mode in modes if k % 2 == 0 else modes[::-1]:
            gc.collect()
            if mode == "gc off":
                gc.disable()
            elif mode == "gc frozen":
                gc.freeze()  # every object so far out of the collections
            try:
                row = loop.loop_breakdown(scenario, seconds, bare=False)
            finally:
                gc.enable()
                gc.unfreeze()
            values[mode].append([row[key] for key in ("per_step_us", "tick_per_step_us",
                                                      "unattributed_us")])  # fmt: skip
    return {
        mode: {key: float(value) for key, value in zip(KEYS, np.median(v, axis=0), strict=True)}
        for mode, v in values.items()
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="studies/zmp_walking_daqp", help="diagrams/STEM")
    parser.add_argument("--seconds", type=float, default=2.0, help="closed loop replayed")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--only", nargs="+", help="config labels (bare is always run)")
    parser.add_argument("--probe", action="store_true", help="the plant step in the loop")
    parser.add_argument("--gc", action="store_true", help="the garbage collector A/B")
    parser.add_argument("--output", type=Path, default=Path("results/loop_unattributed.json"))
    args = parser.parse_args(argv)
    scenario = load_scenario(ROOT / "diagrams" / f"{args.scenario}.yaml")
    configs = CONFIGS
    if args.only:
        unknown = set(args.only) - {label for label, _ in CONFIGS}
        if unknown:
            parser.error(f"unknown configurations: {', '.join(sorted(unknown))}")
        configs = tuple(c for c in CONFIGS if c[0] == "bare" or c[0] in args.only)
    load = os.getloadavg()[0]
    if args.gc:
        rows = gc_ab(scenario, args.seconds, args.rounds)
        print(f"{args.scenario}, {args.seconds} s, {args.rounds} rounds, load {load:.1f}: the "
              "closed loop's CPU us per step")  # fmt: skip
        for mode, row in rows.items():
            print(f"{mode:10s} " + ", ".join(f"{key} {value:.1f}" for key, value in row.items()))
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps({"load_1min": load, "gc": rows}, indent=1))
        return 0
    if args.probe:
        log, sizes = closed_loop_log(scenario, args.seconds)
        if not args.only:
            configs = tuple(c for c in CONFIGS if c[0] in PROBED)
        probe = probe_plant_step(scenario, log, sizes, args.seconds, args.rounds, configs)
        print(
            f"{args.scenario}, {args.seconds} s, {args.rounds} rounds, load {load:.1f}: the "
            "plant's step in each configuration (its twin's contact solve, CPU us)"
        )
        for label, row in probe.items():
            print(f"{label:30s} {row['step_us']:8.1f}")
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps({"load_1min": load, "probe": probe}, indent=1))
        return 0
    rows = measure(scenario, args.seconds, args.rounds, configs)
    print(f"{args.scenario}, {args.seconds} s replayed, {args.rounds} rounds, load {load:.1f}")
    print(f"{'configuration':30s} {'CPU us/step':>11s} {'- bare':>7s} {'python':>7s} {'rest':>7s}"
          "  same state")  # fmt: skip
    for label, r in rows.items():
        print(f"{label:30s} {r['cpu_us']:11.1f} {r['delta_us']:7.1f} {r['python_us']:7.1f} "
              f"{r['rest_us']:7.1f}  {r['same_state']}")  # fmt: skip
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"load_1min": load, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
