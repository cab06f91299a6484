"""The CLF-QP tick's bookkeeping taken apart: each piece of QpController._tick outside
evaluate / assemble / update / solve, timed by checkpoints, tight and closed loop, DAQP.

    python diagrams/studies/tick_bookkeeping.py [--scenarios stand zmp_walking] [--seconds 3]
        [--ticks 3000] [--rounds 1]

The tick runs as an instrumented copy of today's `QpController._tick` and of the stand's and
the ZMP task's `plan` (the same calls in the same order, a perf_counter between pieces: ~0.1 us
each, so the pieces sum to a little more than the tick's plain bookkeeping; a copy: keep it in
step with the code it times). The ClfQp.solve
wrapper's own time ("solve glue") is its call less assemble, update and solve. Prints per
scenario and loop each piece's median [us] and the median of their sum, with the load average.
"""

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

from drake_biped.bench.tick import TICK_BENCH, fixed_input_context, with_solver
from drake_biped.control.clf_qp import ClfQp
from drake_biped.control.controller_io import AT_LIMIT, MODES, RELAXED
from drake_biped.control.qp import ParametricQp
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.tick_kernels import all_finite, finish_tick
from drake_biped.control.tick_kernels import stand_plan as compiled_stand_plan
from drake_biped.diagram import build_diagram
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.systems.lipm_mpc_planner import plan_com_reference
from drake_biped.systems.qp_controller import _SUCCEEDED, QpController
from drake_biped.tasks.base import Plan, Tick
from drake_biped.tasks.stand import StandTask
from drake_biped.tasks.zmp_tracking import ZmpTrackingTask

ROOT = Path(__file__).resolve().parents[2]
clock = time.perf_counter


class Marks:
    """One tick's checkpoints: piece name -> seconds."""

    def __init__(self):
        self.ticks: list[dict[str, float]] = []
        self.current: dict[str, float] | None = None
        self.last = 0.0

    def start(self):
        self.current = {}
        self.last = clock()

    def mark(self, name: str):
        now = clock()
        if self.current is not None:
            self.current[name] = self.current.get(name, 0.0) + now - self.last
        self.last = clock()


MARKS = Marks()
_COMPUTE = ("evaluate", "assemble", "update", "solve")


def _timed(name, method):
    """`method` timed as compute `name` (its time leaves the bookkeeping marks)."""

    def wrapper(*args, **kwargs):
        MARKS.mark("_pending")  # the bookkeeping before it, attributed by the caller's next mark
        start = clock()
        try:
            return method(*args, **kwargs)
        finally:
            end = clock()
            if MARKS.current is not None:
                MARKS.current[name] = MARKS.current.get(name, 0.0) + end - start
            MARKS.last = clock()

    return wrapper


def _flush(name):
    """The pending bookkeeping (before a compute call) and the time since, as `name`."""
    MARKS.mark(name)
    current = MARKS.current
    if current is not None and "_pending" in current:
        current[name] += current.pop("_pending")


def zmp_plan(self, tick: Tick) -> Plan:
    m = MARKS.mark
    wrench = tick.input("foot_wrench")
    m("plan.input foot_wrench")
    plan = tick.input("plan") if self.plan_config is not None else None
    if plan is not None:
        com_x = self._com_ref
        com_x[0], com_x[1], com_x[2] = plan_com_reference(plan, tick.t, *self._plan_args)
        m("plan.input plan + plan_com_reference")
    else:
        com_x = tick.input("com_reference")
        m("plan.input com_reference")
    key = self.contact.walk_plan(
        tick, wrench, self._com_ref if com_x is None else com_x, com_x is not None,
        self.builder.workspace,
    )  # fmt: skip
    m("plan.walk_plan (compiled)")
    if key == 0:
        caps = self._supported_caps
        caps["left"], caps["right"] = self.contact.supported_caps()
    m("plan.caps")
    return self._plans[key]


def stand_plan(self, tick: Tick) -> Plan:
    s = tick.snap
    compiled_stand_plan(
        s.com, s.J_com, s.com_Jdot_v, s.torso_pitch, s.v, tick.memory, self.builder.workspace
    )
    MARKS.mark("plan.stand_plan (compiled)")
    return self._plan


def tick(self, context, discrete_state):
    m = MARKS.mark
    MARKS.start()
    start = clock()
    x = discrete_state.get_mutable_value(self._x)
    m("prepare.get_mutable_value")
    state = self._state_port.Eval(context)
    m("prepare.state Eval")
    if not all_finite(state):
        raise RuntimeError("not finite")
    m("prepare.all_finite")
    extra = {n: x[block] for n, block in self._extra.items()}
    m("prepare.extra views")
    snap = self.robot.evaluate(state, reuse=True)
    _flush("prepare.evaluate call")
    tick = Tick(self._task_ports, context, snap, x[self._memory], extra)
    m("prepare.Tick")
    warm = x[self._warm]
    m("warm view")
    plan = self.task.plan(tick)
    m("plan.return")
    sol = self.task.solve(tick, plan, warm)
    _flush("solve glue (ClfQp.solve + solution)")
    ok = bool(sol.ok)
    outputs, result = plan.problem.outputs, sol.result
    fill = self._fill_start(outputs)
    m("finish: _fill_start")
    finish_tick(
        x, self._finish_blocks, outputs.y, outputs.y_d, fill, sol.u, result.x,
        self.torque_limits, ok, float(result.solve_time), float(sol.V), float(sol.delta),
        MODES[plan.problem.stance], int(result.iterations), bool(plan.late), RELAXED, AT_LIMIT,
    )  # fmt: skip
    m("finish: finish_tick (compiled)")
    tracking = x[self._tracking]
    self.task.update(tick, plan, sol, tracking)
    m("task.update")
    x[self._tick_time] = clock() - start
    m("tick_time")
    MARKS.current["tick"] = clock() - start
    MARKS.ticks.append(MARKS.current)
    MARKS.current = None
    return _SUCCEEDED


def install():
    saved = [
        (QpController, "_tick", QpController._tick),
        (ZmpTrackingTask, "plan", ZmpTrackingTask.plan),
        (StandTask, "plan", StandTask.plan),
        (RobotModel, "evaluate", RobotModel.evaluate),
        (ClfQp, "assemble", ClfQp.assemble),
        (ParametricQp, "update", ParametricQp.update),
        (ParametricQp, "solve", ParametricQp.solve),
    ]
    QpController._tick = tick
    ZmpTrackingTask.plan = zmp_plan
    StandTask.plan = stand_plan
    for cls, name, method in saved[3:]:
        setattr(cls, name, _timed(name if name != "evaluate" else "evaluate", method))
    return saved


def uninstall(saved):
    for cls, name, method in saved:
        setattr(cls, name, method)


def table(ticks, skip):
    rows = ticks[skip:]
    names = []
    for r in rows:
        for k in r:
            if k not in names:
                names.append(k)
    out = {}
    for k in names:
        out[k] = 1e6 * float(np.median([r.get(k, 0.0) for r in rows]))
    book = [r["tick"] - sum(r.get(p, 0.0) for p in _COMPUTE) for r in rows]
    out["= bookkeeping (tick less compute)"] = 1e6 * float(np.median(book))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=["stand", "zmp_walking"])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--ticks", type=int, default=3000)
    args = parser.parse_args(argv)
    for stem in args.scenarios:
        scenario = with_solver(load_scenario(ROOT / "diagrams" / f"{stem}.yaml"), "daqp")
        saved = install()
        try:
            load = os.getloadavg()[0]
            MARKS.ticks = []
            c, ctx = fixed_input_context(build_diagram(scenario), 0.5)
            for _ in range(args.ticks):
                ctx.SetTime(0.5)
                c.EvalUniquePeriodicDiscreteUpdate(ctx)
            tight = table(MARKS.ticks, args.ticks // 10)
            MARKS.ticks = []
            seconds = args.seconds or dict((s, d) for _, s, d in TICK_BENCH)[stem]
            simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
            closed = table(MARKS.ticks, 2)
        finally:
            uninstall(saved)
        print(f"\n{stem} (DAQP), load {load:.1f}: median [us], tight / closed")
        for k in dict.fromkeys([*tight, *closed]):
            print(f"  {k:42s} {tight.get(k, 0.0):7.1f} {closed.get(k, 0.0):7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
