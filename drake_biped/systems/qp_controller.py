"""The one QP controller: a sample-and-hold LeafSystem shell around a task (tasks/)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.framework import (
    Context,
    DiagramBuilder,
    DiscreteValues,
    EventStatus,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import Demultiplexer

from drake_biped.control import compiled
from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.control.controller_io import AT_LIMIT, DIAG, DIAGNOSTICS, MODES, RELAXED
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.tick_kernels import all_finite, finish_tick
from drake_biped.tasks.base import Plan, Task, Tick

# What every tick returns (Drake copies it: one object for all, not a pybind call a tick).
_SUCCEEDED = EventStatus.Succeeded()


class QpController(LeafSystem):
    """
    .. pydrake_system::

        name: QpController
        input_ports:
        - robot_state
        - <the task's inputs> (optional)
        output_ports:
        - actuation
        - diagnostics
        - output_tracking
        - <the task's outputs>
        - state

    Every `period` (and at initialization) it evaluates the robot's state, asks the task for
    the tick's plan (contact, outputs, CLF terms), solves the task's QP and holds the torques
    in its state until the next tick (sample and hold: no algebraic loop, one tick of delay as
    on hardware). On a failed solve it holds the last good torques and warm start and counts
    the failure; a non-finite robot state (the simulation has blown up) is counted the same way
    without a solve. Anything else that goes wrong raises.

    - robot_state: the plant's state (q, v).
    - actuation: joint torques [N m] in the model's actuator order.
    - diagnostics: the entries of controller_io.DIAGNOSTICS.
    - output_tracking: for the task's `tracked` outputs, their actual values, then desired
      values, then 1/0 whether each is tracked now.
    - state: the controller's whole state, one discrete group: the outputs above in that
      order, then the task's memory and the warm start. A diagram reads the outputs from it
      through a C++ Demultiplexer (`output_ports`: no Python per evaluation); the named ports
      are slices of it in Python (a controller on its own, tests).

    One group, not one per output (issue 12 item 1): the tick gets one mutable vector and
    writes views of it, and Drake copies and invalidates one group per tick
    (diagrams/studies/state_groups.py measures the layouts).

    Args:
        model: the model file, parsed into the controller's own plant.
        task: what to track (tasks/); it builds its QP here.
        config: the CLF-QP's gains and limits.
        period: the control tick [s].
        robot: the controller's model, if not parsed from `model` (a model error: scenario
            faults, fault_injection.py).
        solve_fault: maps (t, solution) to the solution the tick uses (an injected failure:
            fault_injection.InjectedSolveFailures); None: the solver's own.
    """

    def __init__(
        self,
        model: str,
        task: Task,
        config: ClfQpConfig,
        period: float = 0.001,
        robot: RobotModel | None = None,
        solve_fault=None,
    ):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self.robot = RobotModel(model) if robot is None else robot
        self.solve_fault = solve_fault
        self.task, self.config, self.period = task, config, period
        self.torque_limits = self.robot.torque_limits(config.torque_limit)
        num_vars = task.build(self.robot, config, period)
        nx = self.robot.indices.nq + self.robot.indices.nv
        self._state_port = self.DeclareVectorInputPort("robot_state", nx)
        self._task_ports = {
            name: self.DeclareVectorInputPort(name, size) for name, size in task.inputs
        }
        # The one group's blocks, in order: the output ports', then memory and warm start.
        memory0 = np.array([v for _, v in task.memory] or [0.0])
        sizes = {
            "actuation": self.robot.indices.nu,
            "diagnostics": len(DIAGNOSTICS),
            "output_tracking": 3 * len(task.tracked),
            **dict(task.outputs),
            "memory": len(memory0),
            "warm_start": num_vars,  # the last solution (the QP's warm start)
        }
        ends = np.cumsum(list(sizes.values())).tolist()
        self._blocks = {
            name: slice(end - size, end)
            for (name, size), end in zip(sizes.items(), ends, strict=True)
        }
        self._port_sizes = list(sizes.values())[:-2] + [len(memory0) + num_vars]
        initial = np.zeros(ends[-1])
        initial[self._blocks["memory"]] = memory0
        self._x = self.DeclareDiscreteState(initial)
        self._u, self._diag = self._blocks["actuation"], self._blocks["diagnostics"]
        self._tracking, self._memory = self._blocks["output_tracking"], self._blocks["memory"]
        self._warm = self._blocks["warm_start"]
        self._extra = {name: self._blocks[name] for name, _ in task.outputs}
        for name in ("actuation", "diagnostics", "output_tracking", *self._extra):
            self.DeclareVectorOutputPort(
                name,
                sizes[name],
                lambda context, out, block=self._blocks[name]: out.SetFromVector(
                    context.get_discrete_state(self._x).value()[block]
                ),
                prerequisites_of_calc={self.xd_ticket()},
            )
        self._state_output = self.DeclareStateOutputPort("state", self._x)
        self._tracked_indices: dict[tuple[str, ...], tuple] = {}
        # finish_tick's blocks; _fill_start's (names list, start) by the list's id
        b = self._blocks
        self._finish_blocks = np.array(
            [b[n].start for n in ("actuation", "warm_start", "output_tracking", "diagnostics")]
            + [self.robot.indices.nu, num_vars, len(task.tracked), len(DIAGNOSTICS)],
            dtype=np.int64,
        )
        self._tick_time = self._diag.start + DIAG["tick_time"]
        self._fill_starts: dict[int, tuple[list, int]] = {}
        # A tick at initialization (no zero torques in the first step), then every period on
        # the plant's grid (offset 0: an offset of one period lands a rounding error off it,
        # and ticks then see the same plant state twice).
        self.DeclareInitializationDiscreteUpdateEvent(self._tick)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._tick)
        # numba's kernels compiled or loaded now, not in the first tick (compiled.warm_up)
        compiled.warm_up()

    def get_robot_state_input_port(self):
        return self._state_port

    def output_ports(self, builder: DiagramBuilder) -> dict[str, OutputPort]:
        """The controller's outputs by name (actuation, diagnostics, output_tracking, the
        task's) for a diagram in `builder`: its `state` split by a C++ Demultiplexer added to
        `builder` (the named ports' values, without a Python call per evaluation)."""
        split = builder.AddNamedSystem(
            f"{self.get_name()}_outputs", Demultiplexer(self._port_sizes)
        )
        builder.Connect(self._state_output, split.get_input_port())
        names = ("actuation", "diagnostics", "output_tracking", *self._extra)
        return {name: split.get_output_port(k) for k, name in enumerate(names)}

    def block(self, name: str) -> slice:
        """Where output `name` (or memory, warm_start) lies in the controller's state."""
        return self._blocks[name]

    # ---- state access -----------------------------------------------------------------------
    def memory(self, state) -> dict[str, float]:
        """The task's memory by name, from a Context or DiscreteValues."""
        values = _state(state)[self._memory]
        return {name: float(values[i]) for i, (name, _) in enumerate(self.task.memory)}

    def set_memory(self, context: Context, values: dict[str, float]) -> None:
        """Sets the task's memory in `context` by name (the names `memory` returns)."""
        current = self.memory(context)
        unknown = set(values) - set(current)
        if unknown:
            raise KeyError(f"no memory {sorted(unknown)} in this task (it has {list(current)})")
        current |= values
        vector = context.get_mutable_discrete_state(self._x).get_mutable_value()[self._memory]
        for i, (name, _) in enumerate(self.task.memory):
            vector[i] = current[name]

    def output_value(self, state, name: str) -> np.ndarray:
        """One of the task's extra outputs (or actuation, diagnostics, output_tracking, warm_start)
        from a Context or DiscreteValues."""
        if name == "memory":
            raise KeyError("memory: see memory()")
        return _state(state)[self._blocks[name]].copy()

    # ---- one tick ---------------------------------------------------------------------------
    def _prepare(self, context: Context, x: np.ndarray | None = None) -> Tick | None:
        """The tick's view, or None for a non-finite robot state. The task's memory and extra
        outputs are views of x (the update's vector, which starts as the current state) when
        given, else of a copy of the Context's."""
        state = self._state_port.Eval(context)
        if not all_finite(state):  # NaN or inf anywhere (compiled: a tenth of numpy's test)
            return None
        if x is None:
            x = context.get_discrete_state(self._x).value().copy()
        extra = {n: x[block] for n, block in self._extra.items()}  # views of x
        snap = self.robot.evaluate(state, reuse=True)  # the tick's: overwritten by the next
        return Tick(self._task_ports, context, snap, x[self._memory], extra)

    def _solve(self, tick: Tick, warm: np.ndarray):
        plan = self.task.plan(tick)
        return plan, self.task.solve(tick, plan, warm)

    def solve_for(self, context: Context):
        """The task's QP solution for `context` (what the next tick computes)."""
        tick = self._prepare(context)
        if tick is None:
            raise ValueError(f"the robot state at t = {context.get_time()} s is not finite")
        return self._solve(tick, context.get_discrete_state(self._x).value()[self._warm])[-1]

    def _fill_tracking(self, plan: Plan, values: np.ndarray) -> None:
        """[actual, desired, active] of the task's `tracked` outputs into `values`: the scatter
        for a stack not consecutive in `tracked` (a consecutive one: finish_tick fills it)."""
        outputs = plan.problem.outputs
        actual, desired, active = self._tracked_blocks(tuple(outputs.names))
        values[:] = 0.0
        values[actual], values[desired], values[active] = outputs.y, outputs.y_d, 1.0

    def _tracked_blocks(self, names: tuple[str, ...]):
        """_tracking_blocks(names), looked up once per names."""
        blocks = self._tracked_indices.get(names)
        if blocks is None:
            blocks = self._tracked_indices[names] = self._tracking_blocks(names)
        return blocks

    def _tracking_blocks(self, names: tuple[str, ...]):
        """Where the QP's outputs `names` go in `output_tracking`: (actual, desired, active)
        indices, slices when they are consecutive in `tracked` (as every task's are)."""
        tracked = self.task.tracked
        j = np.array([tracked.index(self.task.tracked_name(n)) for n in names], dtype=int)
        k = len(tracked)
        if len(j) and np.array_equal(j, np.arange(j[0], j[0] + len(j))):
            return tuple(slice(b * k + j[0], b * k + j[0] + len(j)) for b in range(3))
        return j, k + j, 2 * k + j

    def _tick(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        start = time.perf_counter()
        # The update's vector starts as the current state (Drake copies it in): written in
        # place, through views of its blocks and by one compiled call (finish_tick).
        x = discrete_state.get_mutable_value(self._x)
        tick = self._prepare(context, x)
        if tick is None:
            # The state has blown up or reads NaN (a sensor fault): no QP to solve. Hold the
            # torques, count the failure.
            diag = x[self._diag]
            diag[DIAG["num_failures"]] += 1
            diag[DIAG["qp_ok"]] = 0.0
            return _SUCCEEDED
        plan, sol = self._solve(tick, x[self._warm])  # warm: the last solution
        if self.solve_fault is not None:  # scenario faults: maybe a failed solve instead
            sol = self.solve_fault(context.get_time(), sol)
        ok = bool(sol.ok)  # solved, every entry finite (and whatever the task's QP checks)
        # On a good solve the torques and warm start, output_tracking, the diagnostics (on a
        # failure the last good torques held, the failure counted): one compiled call.
        outputs, result = plan.problem.outputs, sol.result
        fill = self._fill_start(outputs)
        finish_tick(
            x, self._finish_blocks, outputs.y, outputs.y_d, fill, sol.u, result.x,
            self.torque_limits, ok, float(result.solve_time), float(sol.V), float(sol.delta),
            MODES[plan.problem.stance], int(result.iterations), bool(plan.late), RELAXED,
            AT_LIMIT,
        )  # fmt: skip
        tracking = x[self._tracking]
        if fill < 0:
            self._fill_tracking(plan, tracking)
        self.task.update(tick, plan, sol, tracking)  # memory and extra outputs: in place
        x[self._tick_time] = time.perf_counter() - start
        return _SUCCEEDED

    def _fill_start(self, outputs) -> int:
        """Where the stack's outputs start in `tracked` when they are consecutive there (as
        every task's are: finish_tick fills output_tracking), else -1 (_fill_tracking)."""
        names = outputs.names
        cached = self._fill_starts.get(id(names))
        if cached is None or cached[0] is not names:
            actual = self._tracked_blocks(tuple(names))[0]
            if len(self._fill_starts) > 64:  # a task making a new names list each tick
                self._fill_starts.clear()
            cached = self._fill_starts[id(names)] = (
                names,
                actual.start if isinstance(actual, slice) else -1,
            )
        return cached[1]


def _state(state) -> np.ndarray:
    """The controller's one state vector of a Context or DiscreteValues."""
    if isinstance(state, Context):
        return state.get_discrete_state(0).value()
    return state.get_vector(0).value()
