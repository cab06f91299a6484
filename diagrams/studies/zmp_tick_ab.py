"""The CLF-QP tick's compute of another commit against today's, A/B in one process, tick by tick:
the robot's evaluation, the walk's contact decision and swing target, and the QP's assembly.

    python diagrams/studies/zmp_tick_ab.py OLD_COMMIT [--rounds 3] [--seconds 3]
        [--scenarios zmp_walking stand] [--per-run]

OLD_COMMIT's control/planar_dynamics.py, control/robot_model.py, control/clf_qp.py and
tasks/zmp_tracking.py (`git show`) are loaded as modules of their own beside today's; one
controller runs the closed loop (DAQP) and takes the old pieces on every other tick: the old
RobotModel's `evaluate` (a twin of the controller's model), the old ScheduledContact (the walk's
`decide` and `swing_target`), the old `ClfQp.assemble` with the old KKT solve and output-CLF
row. The rest (the controller shell, the outputs, the QP solve) is today's for both. Both
versions give the same numbers (their records are the same bits), so the walk is one walk and
both versions see the same states and the same moments of the machine's load; which version
takes the even ticks (the first of each pair) alternates by round. Prints per
scenario the medians over rounds of each version's tick median and 10th percentile and of its
pieces (bench/tick.TickProfiler) [us], with the 1-minute load average.

--per-run: each version for a whole run instead (the two runs of a round in turns, in this
process): its ticks follow its own, as in a plain run (tick by tick, each version's working set
also pays for the other's).
"""

import argparse
import dataclasses
import os
import sys
import tempfile
from pathlib import Path

from drake_biped.bench.commit_code import import_source, source_at
from drake_biped.bench.tick import ab_markdown, profiled, tick_stats, with_solver
from drake_biped.control import clf_qp, robot_model
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController

ROOT = Path(__file__).resolve().parents[2]
# (module name of the copy, path, its imports of the other copies)
OLD_MODULES = (
    ("planar_dynamics", "drake_biped/control/planar_dynamics.py", ()),
    ("robot_model", "drake_biped/control/robot_model.py", ("planar_dynamics",)),
    ("clf_qp", "drake_biped/control/clf_qp.py", ("robot_model",)),
    ("zmp_tracking", "drake_biped/tasks/zmp_tracking.py", ("robot_model", "clf_qp")),
)
_PACKAGE = {
    "planar_dynamics": "drake_biped.control",
    "robot_model": "drake_biped.control",
    "clf_qp": "drake_biped.control",
}


def load_old(commit: str, folder: Path) -> dict:
    """OLD_MODULES of `commit` as modules `h_old_<name>`, each importing the old copies."""
    modules = {}
    for name, path, imports in OLD_MODULES:
        text = source_at(commit, path)
        for other in imports:
            text = text.replace(
                f"from {_PACKAGE[other]}.{other} import", f"from h_old_{other} import"
            )
        modules[name] = import_source(text, f"h_old_{name}", folder)
    return modules


class Versions:
    """Today's pieces and the old ones, switched tick by tick (`use`)."""

    def __init__(self, old: dict):
        self.old_mod, self.use_old, self._twins = old, False, {}
        self.model = None  # the scenario's model file (the old twin's)
        self.new = {
            "evaluate": robot_model.RobotModel.evaluate,
            "assemble": clf_qp.ClfQp.assemble,
            "kkt": clf_qp._KktWorkspace.solve,
            "write": clf_qp.OutputClf.write,
        }
        self.old = {
            "assemble": old["clf_qp"].ClfQp.assemble,
            "kkt": old["clf_qp"]._KktWorkspace.solve,
            "write": old["clf_qp"].OutputClf.write,
        }
        versions = self

        def evaluate(robot, state, reuse=False):
            if versions.use_old:
                return versions._twin(robot).evaluate(state)
            return versions.new["evaluate"](robot, state, reuse)

        def assemble(qp, snap, problem):
            table = versions.old if versions.use_old else versions.new
            return table["assemble"](qp, snap, problem)

        robot_model.RobotModel.evaluate = evaluate
        clf_qp.ClfQp.assemble = assemble

    def _twin(self, robot):
        twin = self._twins.get(id(robot))
        if twin is None:
            twin = self.old_mod["robot_model"].RobotModel(self.model)
            self._twins[id(robot)] = twin
        return twin

    def use(self, old: bool, controller) -> None:
        self.use_old = old
        table = self.old if old else self.new
        clf_qp._KktWorkspace.solve = table["kkt"]
        clf_qp.OutputClf.write = table["write"]
        task = controller.task
        contacts = getattr(task, "_h_contacts", None)
        if contacts is None and hasattr(task, "contact"):
            c = task.contact
            twin = self.old_mod["zmp_tracking"].ScheduledContact(
                c.schedule, c.switching, controller.robot, controller.config
            )
            contacts = task._h_contacts = (twin, c)
        if contacts is not None:
            task.contact = contacts[0 if old else 1]

    def restore(self) -> None:
        robot_model.RobotModel.evaluate = self.new["evaluate"]
        clf_qp.ClfQp.assemble = self.new["assemble"]
        clf_qp._KktWorkspace.solve = self.new["kkt"]
        clf_qp.OutputClf.write = self.new["write"]


def run(versions: Versions, stem: str, seconds: float, only=None, old_first=True) -> dict:
    """One closed loop, the versions alternating tick by tick, the old one on the even ticks if
    `old_first` else the new one (or `only` the old one, True, or the new one, False): per
    version (present) its ticks' `tick_stats`."""
    scenario = with_solver(load_scenario(ROOT / "diagrams" / f"{stem}.yaml"), "daqp")
    tick, flags = QpController._tick, []
    versions.model, versions._twins = scenario.model, {}

    def alternating(controller, context, discrete_state):
        old = (len(flags) % 2 == 0) == old_first if only is None else only
        versions.use(old, controller)
        flags.append(old)
        return tick(controller, context, discrete_state)

    with profiled((QpController, "_tick", alternating)) as profiler:
        simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
    rows = list(zip(flags, profiler.ticks, strict=True))[2:]  # past the initialization's
    out = {}
    for version, old in (("old", True), ("new", False)):
        ticks = [r for f, r in rows if f == old]
        if ticks:
            out[version] = tick_stats(ticks)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--scenarios", nargs="+", default=["zmp_walking", "stand"])
    parser.add_argument("--per-run", action="store_true", help="a version per run, not per tick")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        versions = Versions(load_old(args.old, Path(folder)))
        results, loads = {s: {"old": [], "new": []} for s in args.scenarios}, []
        try:
            for k in range(args.rounds):
                for stem in args.scenarios:
                    loads.append(os.getloadavg()[0])
                    if args.per_run:  # one run each, in turns
                        order = (True, False) if k % 2 == 0 else (False, True)
                        row = {}
                        for only in order:
                            row |= run(versions, stem, args.seconds, only)
                    else:  # the version on the even ticks (first in each pair) by turns
                        row = run(versions, stem, args.seconds, old_first=k % 2 == 0)
                    for version in ("old", "new"):
                        results[stem][version].append(row[version])
                    print(
                        f"round {k} {stem}: tick median old {row['old']['tick']['median']:.0f}"
                        f" new {row['new']['tick']['median']:.0f} us",
                        flush=True,
                    )
        finally:
            versions.restore()
    print(
        f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}; DAQP; old / new [us], the "
        f"median over {args.rounds} rounds of each version's median (and 10th percentile)\n"
    )
    print(ab_markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
