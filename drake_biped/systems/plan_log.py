"""The planner's references in a run's record, computed after the run from a log of its plan.

A LipmMpcPlanner's plan changes only at its re-plans (its discrete update every
replan_period), so the record logs the plan there (a C++ VectorLogSink on plan_output
publishing every replan_period) instead of the references each tick (the planner's Python
output, evaluated every step), and computes zmp_reference and com_reference after the run at
the record's times with the planner's own computation (LipmMpcPlanner.references_at on the
same floats): the bits a logger of the references would have logged
(tests/test_planner_plan_port.py).

Which plan a logged time reads (Drake's event order): at a time t the simulator handles the
publishes (the loggers') before the discrete updates (the re-plan at t), and the publishes at
t = 0 after the initialization's update. So a logger at t reads the plan of the last re-plan
before t (at t = 0 the initialization's), the plan logged at the re-plan time t_k is the one
read at the times in (t_{k-1}, t_k], and the times past the last logged re-plan read the plan
held at the run's end (the final context's).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import Context, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, VectorLog, VectorLogSink

if TYPE_CHECKING:
    from drake_biped.systems.lipm_mpc_planner import LipmMpcPlanner

# The references output's columns: com_reference then zmp_reference (LipmMpcPlanner).
COLUMNS = {"com_reference": slice(0, 3), "zmp_reference": slice(3, 6)}


class PlanLog:
    """The plan of `planner` (its `plan` port: lipm_mpc_planner.plan_output) logged at its
    re-plans, added to `builder` on the first logged reference (`logger`): one log for both."""

    def __init__(self, planner: LipmMpcPlanner, plan: OutputPort):
        self.planner = planner
        self._plan = plan
        self.sink: VectorLogSink | None = None
        self._last = None  # (the inputs of `references`, its values)

    def logger(self, builder: DiagramBuilder, name: str, clock: VectorLogSink) -> ReferenceLog:
        """The stand-in logger of the reference `name` (COLUMNS), logged at `clock`'s sample
        times (a logger of the same period: the state's)."""
        if self.sink is None:
            self.sink = LogVectorOutput(self._plan, builder, self.planner.replan_period)
            self.sink.set_name(f"{self.planner.get_name()}_plan_logger")
        return ReferenceLog(self, COLUMNS[name], clock)

    def references(self, context: Context, times: np.ndarray) -> np.ndarray:
        """(T, 6): the planner's `references` output at `times` [s] (a logger's sample times,
        none past the context's time) of the run in `context` (the root's)."""
        log = self.sink.FindLog(context)
        plans = [*log.data().T]
        plans.append(self._plan.Eval(self._plan.get_system().GetMyContextFromRoot(context)))
        # Both references of one record from one pass (the last inputs and their values).
        key = (times.tobytes(), log.sample_times().tobytes(), *(p.tobytes() for p in plans))
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        # The first plan logged at or after t is the one read at t (the module's docstring).
        index = np.searchsorted(log.sample_times(), times, side="left")
        floats = {}
        values = np.empty((len(times), 6))
        for i, (t, k) in enumerate(zip(times.tolist(), index.tolist(), strict=True)):
            plan = floats.get(k)
            if plan is None:
                plan = floats[k] = self.planner.plan_floats(plans[k])
            values[i] = self.planner.references_at(t, plan)
        self._last = (key, values)
        return values


class ReferenceLog:
    """Stands in BuiltDiagram.loggers for the VectorLogSink of one planner reference:
    `FindLog` is the VectorLog that logger would hold (its sample times the clock's), computed
    from the plan log; `FindMutableLog` is the plan log's (a reset's Clear empties the log the
    references come from)."""

    def __init__(self, plan_log: PlanLog, columns: slice, clock: VectorLogSink):
        self._plan_log, self._columns, self._clock = plan_log, columns, clock

    def FindLog(self, context: Context) -> VectorLog:  # noqa: N802 (VectorLogSink's name)
        times = self._clock.FindLog(context).sample_times()
        values = self._plan_log.references(context, times)[:, self._columns]
        log = VectorLog(values.shape[1])
        for t, value in zip(times, values, strict=True):
            log.AddData(t, value)
        return log

    def FindMutableLog(self, context: Context) -> VectorLog:  # noqa: N802
        return self._plan_log.sink.FindMutableLog(context)
