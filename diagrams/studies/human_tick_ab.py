"""The human-inspired tick (CLF-QP and CLF-K-QP) with the task code of another commit against
today's, A/B in one process, closed loop: each round simulates each scenario's first seconds
once with each version's task (alternating which goes first), under bench/tick.TickProfiler.

    python diagrams/studies/human_tick_ab.py OLD_COMMIT [--rounds 4] [--seconds 2]
        [--scenarios studies/human_walking_daqp studies/nominal_clf_k_qp_daqp] [--new COMMIT]
        [--interleave]

OLD_COMMIT's tasks/human_walking.py, control/angular_momentum.py and human_inspired/compiled.py
(`git show`) are loaded as modules of their own beside today's, the old task's imports pointed
at the old copies (the rest of the package is today's: the controller shell, the CLF-QP), and
the registry builds the old task for the old runs (`--new COMMIT`: the new side loaded so too,
e.g. the same commit on both sides, an A/A check of the harness). Prints per scenario and
version the medians over rounds of each run's tick median and 10th percentile and of its
pieces [us], with the 1-minute load average. Both versions in one process share its caches
and the machine's load.

--interleave: finer, the two versions' tasks on one controller taking turns tick by tick
(`TickByTick`: both built, the controller's memory and ports shared, their layouts the same),
one run per round: the same walk, the same moments of the machine's load for both (each
version's tick then also follows the other's, which the plain runs do not have).
"""

import argparse
import dataclasses
import os
import sys
import tempfile
from pathlib import Path

from drake_biped.bench.commit_code import import_source, source_at
from drake_biped.bench.tick import ab_markdown, profiled, tick_stats
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.tasks import registry
from drake_biped.tasks.base import Task

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ("studies/human_walking_daqp", "studies/nominal_clf_k_qp_daqp")
# (module name of the copy, path in the repository, its imports of the other copies)
OLD_MODULES = (
    ("human_compiled", "drake_biped/human_inspired/compiled.py", ()),
    (
        "angular_momentum",
        "drake_biped/control/angular_momentum.py",
        (
            (
                "from drake_biped.human_inspired import compiled as human_compiled",
                "import {prefix}human_compiled as human_compiled",
            ),
        ),
    ),
    (
        "human_walking",
        "drake_biped/tasks/human_walking.py",
        (
            (
                "from drake_biped.human_inspired import compiled\n",
                "import {prefix}human_compiled as compiled\n",
            ),
            (
                "from drake_biped.control.angular_momentum import (",
                "from {prefix}angular_momentum import (",
            ),
        ),
    ),
)


def load_old(commit: str, folder: Path, prefix: str = "_old_"):
    """OLD_MODULES of `commit`, imported from `folder` (numba caches their kernels there) as
    modules named `prefix` + name."""
    module = None
    for name, path, imports in OLD_MODULES:
        text = source_at(commit, path)
        for old, new in imports:
            if old not in text:
                raise ValueError(f"{commit}:{path} has no line {old!r} to point at the old copy")
            text = text.replace(old, new.format(prefix=prefix))
        module = import_source(text, prefix + name, folder)
    return module  # the task's module


class TickByTick(Task):
    """Two tasks on one controller, taking turns tick by tick (`turns`: whose each tick was,
    0 the first, 1 the second); the controller's memory and ports are the second's."""

    def __init__(self, first: Task, second: Task):
        self.sides, self.turns = (first, second), []
        self.tracked, self.inputs, self.memory = second.tracked, second.inputs, second.memory

    def build(self, robot, config, period):
        (size,) = {task.build(robot, config, period) for task in self.sides}
        self.outputs = self.sides[1].outputs  # (a task's outputs may be made in build)
        return size

    def plan(self, tick):
        self.current = self.sides[len(self.turns) % 2]
        self.turns.append(len(self.turns) % 2)
        return self.current.plan(tick)

    def solve(self, tick, plan, warm):
        return self.current.solve(tick, plan, warm)

    def update(self, tick, plan, solution, tracking):
        self.current.update(tick, plan, solution, tracking)

    def tracked_name(self, output_name):
        return self.sides[1].tracked_name(output_name)


def run_interleaved(scenario, seconds: float, makers: dict, order: tuple[str, str]) -> dict:
    """One closed-loop run with both versions' tasks taking turns (TickByTick), `order`'s
    first on the first tick: by version, its ticks' `tick_stats`."""
    tasks = []

    def make(task, model):
        tasks.append(TickByTick(*(makers[version](task, model) for version in order)))
        return tasks[-1]

    with profiled((registry, "make_human_walking", make)) as profiler:
        simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
    turns = tasks[-1].turns  # one plan per tick
    assert len(turns) == len(profiler.ticks)
    return {
        version: tick_stats(
            [t for t, side in zip(profiler.ticks, turns, strict=True) if side == k][1:]
        )
        for k, version in enumerate(order)
    }


def run(scenario, seconds: float, make) -> dict:
    """One closed-loop run with the registry's human task made by `make`: its `tick_stats`."""
    with profiled((registry, "make_human_walking", make)) as profiler:
        simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
    return tick_stats(profiler.ticks[1:])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", help="the commit whose task code is the A side")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    parser.add_argument("--new", help="a commit for the new side too (default: this checkout)")
    parser.add_argument("--interleave", action="store_true", help="tick by tick, one run")
    args = parser.parse_args(argv)
    folder = Path(tempfile.mkdtemp(prefix="human_tick_ab_"))
    makers = {"old": load_old(args.old, folder).make_human_walking}
    makers["new"] = (
        registry.make_human_walking
        if args.new is None
        else load_old(args.new, folder, "_new_").make_human_walking
    )
    scenarios = {s: load_scenario(ROOT / "diagrams" / f"{s}.yaml") for s in args.scenarios}
    rows = {s: {v: [] for v in makers} for s in scenarios}
    loads = []
    for k in range(args.rounds):
        for stem, scenario in scenarios.items():
            order = ("old", "new") if k % 2 == 0 else ("new", "old")
            if args.interleave:
                loads.append(os.getloadavg()[0])
                by_version = run_interleaved(scenario, args.seconds, makers, order)
            else:
                by_version = {}
                for version in order:
                    loads.append(os.getloadavg()[0])
                    by_version[version] = run(scenario, args.seconds, makers[version])
            for version in order:
                row = by_version[version]
                rows[stem][version].append(row)
                print(
                    f"round {k} {stem} {version}: tick {row['tick']['median']:.0f} us, "
                    f"bookkeeping {row['bookkeeping']['median']:.0f} us",
                    flush=True,
                )
    print(
        f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}; old {args.old} / new "
        f"({args.new or 'this checkout'}), closed loop"
        f"{', tick by tick' if args.interleave else ''}, the first {args.seconds} s; per piece "
        f"the median over {args.rounds} rounds of each run's median (and 10th percentile) [us]\n"
    )
    print(ab_markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
