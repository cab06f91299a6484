"""The closed loop taken apart around the controller tick: where a plant step's time goes.

`LoopProfiler` times, for the length of a `with` block, every Python callback of the closed
loop (by wrapping their class attributes, like tick.TickProfiler does inside the tick): the
controller's tick, the COM sensor's outputs, the foot wrench sensor's sample, the LIPM-MPC
planner's re-plan and outputs, the push injector's outputs and checks, and the run monitor
(run.RunMonitor, called every step). `loop_breakdown` simulates a scenario with it and splits
the run's time per plant step into the tick, each of those pieces, and the rest (unattributed):
the contact solver and Drake's own work (event dispatch, the loggers' copies, the calls into
Python), with the bare plant's step (tick.bare_plant_step: the plant alone, the run's torques
replayed) measured right after in the same process. What the unattributed rest is made of
is measured by diagrams/studies/loop_unattributed.py: mostly the plant's step itself, slower in
the closed loop than alone (the loop's Python evicts its working set from cache: --probe), and
the calls into each Python system beyond its own callback's time. `clock`: "cpu" (this thread's
CPU time: on a machine shared with other jobs the wall clock also counts their turns on the
cores) or "wall". Each wrapper adds about a microsecond per call. The loggers' share is
measured A/B (`loggers="none"`: every logger's period pushed past the run, so each samples
once, at the start).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import time

import numpy as np

from drake_biped.bench.tick import bare_plant_step

TICK = "controller tick"
# (label, module, class name, methods): the loop's Python callbacks. A method that calls another
# of the list is timed inclusively (the planner's outputs compute its plan now, a cache entry,
# in whichever is evaluated first).
CALLBACKS = (
    (TICK, "drake_biped.systems.qp_controller", "QpController", ("_tick",)),
    ("COM sensor", "drake_biped.systems.com_sensor", "CenterOfMassSensor",
     ("_calc_x_state", "_calc_com_output")),
    ("foot wrench sensor", "drake_biped.systems.foot_wrench_sensor", "FootWrenchSensor",
     ("_update",)),
    ("planner re-plan", "drake_biped.systems.lipm_mpc_planner", "LipmMpcPlanner", ("_replan",)),
    ("planner outputs", "drake_biped.systems.lipm_mpc_planner", "LipmMpcPlanner",
     ("_calc_references", "_calc_com", "_calc_zmp", "_calc_failures")),
    ("push injector", "drake_biped.systems.push_injector", "PushInjector",
     ("_calc_spatial", "_calc_force", "_check_phase", "_check_request")),
    ("run monitor", "drake_biped.run", "RunMonitor", ("__call__",)),
    ("run monitor", "drake_biped.run", "_Monitor", ("__call__",)),  # (its name before)
)  # fmt: skip


class LoopProfiler:
    """Total time [s] and calls of each CALLBACKS piece, while active (a context manager);
    `clock` a time.* clock (perf_counter: wall, thread_time: this thread's CPU)."""

    def __init__(self, callbacks=CALLBACKS, clock=time.perf_counter):
        self.callbacks, self._clock = callbacks, clock
        self.seconds = {label: 0.0 for label, *_ in callbacks}
        self.calls = dict.fromkeys(self.seconds, 0)
        self._saved = []

    def _timed(self, label: str, method):
        clock = self._clock

        @functools.wraps(method)
        def wrapper(*args, **kwargs):
            start = clock()
            try:
                return method(*args, **kwargs)
            finally:
                self.seconds[label] += clock() - start
                self.calls[label] += 1

        return wrapper

    def __enter__(self):
        import importlib

        for label, module, name, methods in self.callbacks:
            cls = getattr(importlib.import_module(module), name, None)
            for method in methods:
                if cls is None or method not in cls.__dict__:
                    continue  # (another version of the package: that piece is absent)
                original = cls.__dict__[method]
                self._saved.append((cls, method, original))
                setattr(cls, method, self._timed(label, original))
        return self

    def __exit__(self, *exc):
        for cls, method, original in reversed(self._saved):
            setattr(cls, method, original)
        self._saved.clear()


@contextlib.contextmanager
def _loggers_silenced(silence: bool):
    """While active and `silence`, the diagram's loggers sample once a million seconds (the
    signals' and the planner's plan log's)."""
    if not silence:
        yield
        return
    import drake_biped.diagram as diagram
    import drake_biped.systems.plan_log as plan_log

    log_vector_output = diagram.LogVectorOutput
    modules = (diagram, plan_log)
    for module in modules:
        module.LogVectorOutput = lambda port, builder, period: log_vector_output(port, builder, 1e6)
    try:
        yield
    finally:
        for module in modules:
            module.LogVectorOutput = log_vector_output


def loop_breakdown(
    scenario,
    duration: float,
    loggers: str = "all",
    monitor: bool = True,
    bare: bool = True,
    callbacks=CALLBACKS,
    clock: str = "cpu",
) -> dict:
    """The scenario's first `duration` s, its time per plant step [us] (`clock` "cpu" or
    "wall") taken apart: the tick, each other Python callback of `callbacks`, and the rest
    (`loggers`: "all" as built, or "none"; `monitor`: the run's fall monitor, or none; `bare`:
    also the bare plant's step). The real-time factor is the wall clock's."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_biped import run
    from drake_biped.diagram import build_diagram

    if clock not in ("cpu", "wall"):
        raise ValueError(f"clock must be 'cpu' or 'wall', got {clock!r}")
    piece_clock, total_clock = (
        (time.thread_time, time.process_time)
        if clock == "cpu"
        else (time.perf_counter, time.perf_counter)
    )
    scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
    with _loggers_silenced(loggers == "none"), LoopProfiler(callbacks, piece_clock) as pieces:
        built = build_diagram(scenario)
        simulator = Simulator(built.diagram)
        ApplySimulatorConfig(scenario.simulator_config, simulator)
        context = simulator.get_mutable_context()
        built.set_initial_state(context)
        if monitor:
            monitor_class = getattr(run, "RunMonitor", None) or run._Monitor
            simulator.set_monitor(monitor_class(built, scenario.duration, progress=False))
        start, total_start = time.perf_counter(), total_clock()
        simulator.Initialize()
        simulator.AdvanceTo(scenario.simulator_config.start_time + scenario.duration)
        wall, total = time.perf_counter() - start, total_clock() - total_start
    sim_time = context.get_time() - scenario.simulator_config.start_time
    steps = max(1, round(sim_time / scenario.plant_config.time_step))
    per_step = 1e6 / steps
    tick = pieces.seconds.get(TICK, 0.0)
    row = {
        "clock": clock,
        "per_step_us": total * per_step,
        "tick_per_step_us": tick * per_step,
        "rest_of_loop_us": (total - tick) * per_step,
    }
    for label, seconds in pieces.seconds.items():
        if pieces.calls[label] and label != TICK:
            row[f"{label} [us/step]"] = seconds * per_step
            row[f"{label} [calls]"] = pieces.calls[label]
    row["unattributed_us"] = (total - sum(pieces.seconds.values())) * per_step
    row["sim_time_s"] = sim_time
    row["real_time_factor"] = sim_time / wall
    if bare and loggers == "all":
        from drake_biped.analysis.records import collect_log
        from drake_biped.systems.com_sensor import com_states

        log = collect_log(
            built.loggers, context, built.plant, scenario.model, built.controller.task.tracked
        )
        if "com" not in built.loggers:  # the record's COM, computed after the run
            start = total_clock()
            com_states(built.plant, np.hstack([log.q, log.v]))
            row["COM after the run [us/step]"] = (total_clock() - start) * per_step
        row["bare_plant_step_us"] = bare_plant_step(scenario, log, min(sim_time, 2.0), total_clock)
    return row


def closed_loop_run(scenario, seconds: float):
    """The scenario's first `seconds` simulated as drake_biped.diagram.build_diagram builds it
    at the call (a variant's under systems_from): (built, its context at the end, the run's log).
    The studies' closed-loop runs (loop_floor, loop_variants, loop_unattributed)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    import drake_biped.diagram as diagram
    from drake_biped.analysis.records import collect_log

    scenario = dataclasses.replace(scenario, duration=seconds)
    built = diagram.build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()  # (keeps the simulator alive)
    built.set_initial_state(context)
    simulator.AdvanceTo(scenario.simulator_config.start_time + seconds)
    log = collect_log(
        built.loggers, context, built.plant, scenario.model, built.controller.task.tracked
    )
    return built, context, log


# Where build_diagram (and the task registry, for the planner) looks the loop's systems up.
_BUILDERS = ("drake_biped.diagram", "drake_biped.tasks.registry")
SYSTEMS = ("CenterOfMassSensor", "FootWrenchSensor", "LipmMpcPlanner", "PushInjector")


@contextlib.contextmanager
def com_logged_in_loop():
    """While active, build_diagram logs the COM sensor's `com` output in the loop (a Python call
    every tick), as the versions before the record computed it from the state log did (with no
    fault the same bits; under model or sensor faults the sensor's is the controller's estimate,
    the record's the true COM)."""
    import drake_biped.diagram as diagram

    saved = diagram.FROM_STATE_LOG
    diagram.FROM_STATE_LOG = ()
    try:
        yield
    finally:
        diagram.FROM_STATE_LOG = saved


@contextlib.contextmanager
def systems_from(module_prefix: str):
    """While active, build_diagram builds the loop's SYSTEMS from the modules
    `module_prefix`.com_sensor, .foot_wrench_sensor, .lipm_mpc_planner and .push_injector
    (e.g. another version's copies: tests/loop_before/); yields CALLBACKS for those modules
    (loop_breakdown's `callbacks`). When `module_prefix` also holds a diagram.py (another
    version's drake_biped/diagram.py copied beside its systems), the diagram is built by its
    build_diagram with its qp_controller.QpController (another version's controller and the
    wiring it needs); else with today's controller and builder."""
    import importlib.util

    if importlib.util.find_spec(f"{module_prefix}.diagram") is not None:
        with _controller_from(module_prefix), _systems_from(module_prefix) as callbacks:
            yield tuple(
                (label, f"{module_prefix}.qp_controller" if label == TICK else module, name, m)
                for label, module, name, m in callbacks
            )
        return
    with _systems_from(module_prefix) as callbacks:
        yield callbacks


@contextlib.contextmanager
def _controller_from(module_prefix: str):
    """While active, drake_biped.diagram.build_diagram is `module_prefix`.diagram's, building
    `module_prefix`.qp_controller's QpController."""
    import importlib

    import drake_biped.diagram as diagram

    builder = importlib.import_module(f"{module_prefix}.diagram")
    builder.QpController = importlib.import_module(f"{module_prefix}.qp_controller").QpController
    saved = diagram.build_diagram
    diagram.build_diagram = builder.build_diagram
    try:
        yield
    finally:
        diagram.build_diagram = saved


@contextlib.contextmanager
def _systems_from(module_prefix: str):
    import importlib
    import importlib.util
    import inspect

    files = ("com_sensor", "foot_wrench_sensor", "lipm_mpc_planner", "push_injector")
    classes = {
        name: getattr(importlib.import_module(f"{module_prefix}.{file}"), name)
        for name, file in zip(SYSTEMS, files, strict=True)
    }
    # An older version's constructor behind today's signature; functools.wraps keeps the
    # class's module and name on the factory (what build_diagram's callers and tests see).
    com = classes["CenterOfMassSensor"]
    if "plant_context" not in inspect.signature(com).parameters:  # an older one: a plant alone
        classes["CenterOfMassSensor"] = functools.wraps(com, updated=())(
            lambda plant, plant_context=None: com(plant)
        )
    wrench = classes["FootWrenchSensor"]
    if "moments" not in inspect.signature(wrench).parameters:  # an older one: always moments
        classes["FootWrenchSensor"] = functools.wraps(wrench, updated=())(
            lambda plant, period, moments=True: wrench(plant, period)
        )
    saved = []
    builders = list(_BUILDERS)
    if importlib.util.find_spec(f"{module_prefix}.diagram") is not None:
        builders.append(f"{module_prefix}.diagram")  # (its own builder, _controller_from)
    for module in map(importlib.import_module, builders):
        for name, cls in classes.items():
            if hasattr(module, name):
                saved.append((module, name, getattr(module, name)))
                setattr(module, name, cls)
    try:
        yield tuple(
            (label, f"{module_prefix}.{module.rsplit('.', 1)[1]}" if name in SYSTEMS else module,
             name, methods)
            for label, module, name, methods in CALLBACKS
        )  # fmt: skip
    finally:
        for module, name, cls in reversed(saved):
            setattr(module, name, cls)


LOOP_BENCH = ("zmp_walking", "unified_qp", "nominal_clf_qp")  # apps/bench.py --loop


def bench_loop(duration: float, stems=LOOP_BENCH, solver: str = "daqp") -> list[dict]:
    """loop_breakdown of each scenario's first `duration` s with `solver` (apps/bench.py)."""
    import os

    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.bench.tick import with_solver
    from drake_biped.scenario import load_scenario

    rows = []
    for stem in stems:
        scenario = with_solver(load_scenario(DIAGRAMS / f"{stem}.yaml"), solver)
        load = os.getloadavg()[0]
        rows.append({"scenario": stem, "load_1min": load} | loop_breakdown(scenario, duration))
    keys = list(dict.fromkeys(key for row in rows for key in row))  # a piece absent: NaN
    return [{key: row.get(key, math.nan) for key in keys} for row in rows]


def tight_calls(built, context) -> dict:
    """{piece: a call of it} for a built diagram and its root `context` (its time set anew
    before each call, so every output recomputes): the loop's pieces on fixed inputs, their
    working set in cache (the closed loop's factor over these is its cold-cache cost)."""
    diagram = built.diagram
    calls = {}

    def evaluate(system, *ports):
        own = system.GetMyContextFromRoot(context)
        ports = [system.GetOutputPort(name) for name in ports]

        def call():
            context.SetTime(context.get_time())  # invalidates the time-dependent values
            for port in ports:
                port.Eval(own)

        return call

    calls["COM sensor"] = evaluate(diagram.GetSubsystemByName("com_sensor"), "com")
    sensor = diagram.GetSubsystemByName("foot_wrench_sensor")
    own = sensor.GetMyContextFromRoot(context)

    def sample():
        context.SetTime(context.get_time())
        sensor.EvalUniquePeriodicDiscreteUpdate(own)

    calls["foot wrench sensor"] = sample
    if built.planner is not None:
        outputs = evaluate(built.planner, "com_reference", "zmp_reference")
        calls["planner outputs"] = outputs
    if diagram.HasSubsystemNamed("push_injector"):
        push = evaluate(
            diagram.GetSubsystemByName("push_injector"), "applied_spatial_force", "push_force"
        )
        calls["push injector"] = push
    return calls


def tight_ab(scenario, t: float, variants: dict, batches: int = 20, size: int = 200) -> dict:
    """{variant: {piece: median CPU us per call}}: each variant's diagram simulated to `t`
    (variants: {name: a context manager factory that builds its systems, e.g. systems_from}),
    then its pieces called in batches of `size`, the variants interleaved batch by batch."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_biped.diagram import build_diagram

    calls = {}
    for name, systems in variants.items():
        with systems():
            built = build_diagram(scenario)
        simulator = Simulator(built.diagram)
        ApplySimulatorConfig(scenario.simulator_config, simulator)
        built.set_initial_state(simulator.get_mutable_context())
        simulator.AdvanceTo(t)
        calls[name] = (simulator, tight_calls(built, simulator.get_mutable_context()))
    times = {name: {piece: [] for piece in pieces} for name, (_, pieces) in calls.items()}
    for _ in range(batches):
        for name, (_, pieces) in calls.items():
            for piece, call in pieces.items():
                start = time.process_time()
                for _ in range(size):
                    call()
                times[name][piece].append(1e6 * (time.process_time() - start) / size)
    return {
        name: {piece: float(np.median(values)) for piece, values in pieces.items()}
        for name, pieces in times.items()
    }
