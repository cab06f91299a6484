"""The CLF-QP tick's bookkeeping before and after this round (H2), A/B tick by tick in one
closed loop: the stand's and the ZMP walk's `plan` as separate calls (capture_com,
ScheduledContact's decide and swing_target, com_torso_sole, new ClfProblem and Plan, remember
in `update`) against one compiled call (tick_kernels.stand_plan, walk_plan), and the shell's end
as separate calls (two state writes, fill_tracking, relaxed_at_limit, write_diagnostics)
against finish_tick (the `valued` inputs, 7b5e375, were reverted in 12ab78b: both versions ask
HasValue every read).

    python diagrams/studies/bookkeeping_ab.py [--rounds 3] [--seconds 3]
        [--scenarios zmp_walking stand] [--piece all | plan_com_reference]

--piece: `all` (default) the whole round's old pieces; `plan_com_reference` today's tick with
the old plan_com_reference (the plan's numpy rows through interpolate_plan, as at 5f93a78).

The old pieces are written out here as they were at commit 5f93a78 (they call today's kernels
and helpers, which those calls are); both versions give the same bits, so the walk is one walk
and both see the same states and moments of load; which version takes the even ticks
alternates by round. Prints per scenario the medians over rounds of each version's tick and
bookkeeping median and 10th percentile [us], with the load average.
"""

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

from drake_biped.bench.tick import PIECES, TickProfiler, with_solver
from drake_biped.control import tick_kernels
from drake_biped.control.clf_qp import ClfProblem
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.controller_io import AT_LIMIT, MODES, RELAXED
from drake_biped.control.tick_kernels import all_finite, fill_tracking
from drake_biped.planning.lipm_mpc import interpolate_plan
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import _SUCCEEDED, QpController
from drake_biped.tasks import zmp_tracking
from drake_biped.tasks.base import Plan, Tick
from drake_biped.tasks.stand import StandTask, capture_com
from drake_biped.tasks.zmp_tracking import ZmpTrackingTask

ROOT = Path(__file__).resolve().parents[2]


def old_plan_com_reference(plan, t, horizon_steps, dt, omega):
    n = horizon_steps
    X, U = plan[1 : 4 + 3 * n].reshape(n + 1, 3), plan[4 + 3 * n :]
    xc, vc, xz = interpolate_plan(X, U, t - float(plan[0]), dt, omega).tolist()
    return [xc, vc, omega**2 * (xc - xz)]


def old_zmp_plan(self, tick: Tick) -> Plan:
    x0, z0 = capture_com(self, tick)
    decision = self.contact.decide(self, tick)
    plan = tick.input("plan") if self.plan_config is not None else None
    if plan is not None:
        com_x = old_plan_com_reference(plan, tick.t, *self._plan_args)
    else:
        com_x = tick.input("com_reference")
        com_x = com_x.tolist() if com_x is not None else (x0, 0.0, 0.0)
    outputs = self.builder.com_torso_sole(
        tick.snap,
        com_x,
        (z0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        decision.swing,
        self.contact.swing_target(tick.t, decision),
    )
    problem = ClfProblem(decision.stance, outputs, decision.fz_max)
    return Plan(problem, late=decision.late, data={"decision": decision})


def old_zmp_update(self, tick, plan, solution, tracking) -> None:
    self.contact.remember(self, tick, plan.data["decision"])


def old_stand_plan(self, tick: Tick) -> Plan:
    x0, z0 = capture_com(self, tick)
    outputs = self.builder.com_torso_sole(
        tick.snap, (x0, 0.0, 0.0), (z0, 0.0, 0.0), (0.0, 0.0, 0.0)
    )
    return Plan(ClfProblem(BOTH, outputs))


def relaxed_at_limit(delta, u, limits) -> bool:
    return delta > RELAXED and tick_kernels.any_at_limit(u, limits, AT_LIMIT)


def write_diagnostics(diag, ok, result, V, delta, stance, late, tick_time, at_limit) -> None:
    tick_kernels.write_diagnostics(
        diag, bool(ok), float(result.solve_time), float(V), float(delta), MODES[stance],
        int(result.iterations), bool(late), tick_time, bool(at_limit),
    )  # fmt: skip


def old_fill_tracking(self, plan: Plan, values) -> None:
    outputs = plan.problem.outputs
    actual, desired, active = self._tracked_blocks(tuple(outputs.names))
    if isinstance(actual, slice):  # consecutive in `tracked`: one compiled call
        fill_tracking(values, outputs.y, outputs.y_d, actual.start, len(self.task.tracked))
        return
    values[:] = 0.0
    values[actual], values[desired], values[active] = outputs.y, outputs.y_d, 1.0


def old_tick(self, context, discrete_state):
    start = time.perf_counter()
    x = discrete_state.get_mutable_value(self._x)
    diag = x[self._diag]
    state = self._state_port.Eval(context)  # _prepare(context, discrete_state)
    if not all_finite(state):
        raise RuntimeError("a non-finite state")
    x = discrete_state.get_mutable_value(self._x)
    extra = {n: x[block] for n, block in self._extra.items()}
    snap = self.robot.evaluate(state, reuse=True)
    tick = Tick(self._task_ports, context, snap, x[self._memory], extra)
    warm = x[self._warm]
    plan, sol = self._solve(tick, warm)
    ok = sol.ok
    if ok:
        x[self._u] = sol.u
        warm[:] = sol.result.x
    tracking = x[self._tracking]
    old_fill_tracking(self, plan, tracking)
    self.task.update(tick, plan, sol, tracking)
    at_limit = ok and sol.delta > RELAXED and relaxed_at_limit(sol.delta, sol.u, self.torque_limits)
    write_diagnostics(
        diag, ok, sol.result, sol.V, sol.delta, plan.problem.stance, plan.late,
        time.perf_counter() - start, at_limit,
    )  # fmt: skip
    return _SUCCEEDED


OLD = {ZmpTrackingTask: (old_zmp_plan, old_zmp_update), StandTask: (old_stand_plan, None)}


def run(stem: str, seconds: float, old_first: bool, piece: str = "all") -> dict:
    scenario = with_solver(load_scenario(ROOT / "diagrams" / f"{stem}.yaml"), "daqp")
    new_tick, flags = QpController._tick, []
    new_reference = zmp_tracking.plan_com_reference

    def alternating(controller, context, discrete_state):
        old = (len(flags) % 2 == 0) == old_first
        flags.append(old)
        task = controller.task
        if piece == "plan_com_reference":
            zmp_tracking.plan_com_reference = old_plan_com_reference if old else new_reference
            return new_tick(controller, context, discrete_state)
        if old:
            plan, update = OLD[type(task)]
            task.plan = plan.__get__(task)
            if update is not None:
                task.update = update.__get__(task)
            return old_tick(controller, context, discrete_state)
        task.__dict__.pop("plan", None)
        task.__dict__.pop("update", None)
        return new_tick(controller, context, discrete_state)

    QpController._tick = alternating
    try:
        with TickProfiler() as profiler:
            simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
    finally:
        QpController._tick = new_tick
        zmp_tracking.plan_com_reference = new_reference
    rows = list(zip(flags, profiler.ticks, strict=True))[2:]
    out = {}
    for version, old in (("old", True), ("new", False)):
        tick = np.array([r["tick"] for f, r in rows if f == old])
        book = tick - np.array([sum(r[p] for p in PIECES) for f, r in rows if f == old])
        for name, values in (("tick", tick), ("bookkeeping", book)):
            out[version, name, "median"] = 1e6 * float(np.median(values))
            out[version, name, "p10"] = 1e6 * float(np.percentile(values, 10))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--scenarios", nargs="+", default=["zmp_walking", "stand"])
    parser.add_argument("--piece", choices=("all", "plan_com_reference"), default="all")
    args = parser.parse_args(argv)
    results, loads = {s: [] for s in args.scenarios}, []
    for k in range(args.rounds):
        for stem in args.scenarios:
            loads.append(os.getloadavg()[0])
            results[stem].append(run(stem, args.seconds, k % 2 == 0, args.piece))
            row = results[stem][-1]
            print(
                f"round {k} {stem:12s} tick old / new {row['old', 'tick', 'median']:.0f} / "
                f"{row['new', 'tick', 'median']:.0f}, bookkeeping "
                f"{row['old', 'bookkeeping', 'median']:.0f} / "
                f"{row['new', 'bookkeeping', 'median']:.0f} us",
                flush=True,
            )
    print(
        f"\n{args.piece}: load {min(loads):.1f}-{max(loads):.1f}; DAQP; medians over "
        f"{args.rounds} rounds [us], old / new"
    )
    print("| scenario | tick median | tick p10 | bookkeeping median | bookkeeping p10 |")
    print("|---|---|---|---|---|")
    for stem, rows in results.items():
        cells = []
        for name in ("tick", "bookkeeping"):
            for stat in ("median", "p10"):
                old, new = (np.median([r[v, name, stat] for r in rows]) for v in ("old", "new"))
                cells.append(f"{old:.0f} / {new:.0f}")
        print(f"| {stem} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
