"""The task interface of the one QP controller (systems/qp_controller.py).

The controller shell evaluates the robot, holds the torques, counts failures and writes the
diagnostics and the tracked outputs; a task says everything else, as dairlib's OSC takes
tracking data and TSID its tasks: which inputs, state and extra outputs it declares, which
outputs it tracks (in error coordinates, outputs.py), which soles support, which extra CLF
terms and QP blocks it needs (it builds its QP), and what it remembers from tick to tick.
"""

from __future__ import annotations

import abc
import dataclasses
import functools

import numpy as np

from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.robot_model import RobotModel, RobotSnapshot

_UNREAD = object()  # an input not read yet this tick


@dataclasses.dataclass
class Plan:
    """What a task asks of its QP this tick.

    Attributes:
        problem: the CLF-QP's stance, outputs, caps and further terms' targets.
        late: True while the task waits for a late touchdown (diagnostics).
        data: anything else the task's `solve` and `update` need from `plan`.
    """

    problem: ClfProblem
    late: bool = False
    data: dict = dataclasses.field(default_factory=dict)


class Tick:
    """One tick's view for a task: time, snapshot, inputs and writable views of its state.

    Attributes:
        t: the time [s].
        snap: the robot's state, evaluated.
        memory: the task's memory: a view of the tick's update vector (QpController's one state
            group), written in place (outside a tick, by `solve_for`: of a copy).
        outputs: the task's extra outputs by name: views of the same vector.
    """

    def __init__(self, ports: dict, context, snap: RobotSnapshot, memory: np.ndarray, outputs):
        self._ports, self._context = ports, context
        self._inputs: dict[str, np.ndarray | None] = {}
        self.t = context.get_time()
        self.snap = snap
        self.memory = memory
        self.outputs = outputs

    def input(self, name: str) -> np.ndarray | None:
        """The value at the task's input port `name`, or None when it is not connected (read
        once per tick: a task may ask several times)."""
        value = self._inputs.get(name, _UNREAD)  # (not try/except: a raise costs 1-2 us)
        if value is _UNREAD:
            port = self._ports[name]
            value = port.Eval(self._context) if port.HasValue(self._context) else None
            self._inputs[name] = value
        return value


class Task(abc.ABC):
    """A controller task. Subclasses set the class attributes and implement the methods.

    Attributes:
        tracked: the names on the `output_tracking` port (saved in the log with it).
        inputs: (name, size) of the task's vector input ports, all optional.
        memory: (name, initial value) of what one tick hands the next.
        outputs: (name, size) of the task's extra state output ports (zero until set).
    """

    tracked: tuple[str, ...] = ()
    inputs: tuple[tuple[str, int], ...] = ()
    memory: tuple[tuple[str, float], ...] = ()
    outputs: tuple[tuple[str, int], ...] = ()

    @functools.cached_property
    def _memory_index(self) -> dict[str, int]:
        return {name: i for i, (name, _) in enumerate(self.memory)}

    def mem(self, tick: Tick, name: str) -> float:
        return tick.memory.item(self._memory_index[name])  # a Python float, no numpy scalar

    def set_mem(self, tick: Tick, name: str, value: float) -> None:
        tick.memory[self._memory_index[name]] = value

    @abc.abstractmethod
    def build(self, robot: RobotModel, config: ClfQpConfig, period: float) -> int:
        """Builds the task's QP for `robot`; returns its number of variables (the warm start's
        size). Called once by the controller's constructor."""

    @abc.abstractmethod
    def plan(self, tick: Tick) -> Plan:
        """Decides the contact and the outputs; may fill first-tick values into tick.memory."""

    @abc.abstractmethod
    def solve(self, tick: Tick, plan: Plan, warm: np.ndarray):
        """Solves the task's QP; returns a solution with u, ok, result, V and delta."""

    def update(self, tick: Tick, plan: Plan, solution, tracking: np.ndarray) -> None:  # noqa: B027
        """After the solve (ok or not): updates tick.memory and tick.outputs and may amend the
        `tracking` vector ([actual, desired, active] of `tracked`). Default: nothing."""

    def tracked_name(self, output_name: str) -> str:
        """The `tracked` entry an output of the QP is reported under (default: its own)."""
        return output_name
