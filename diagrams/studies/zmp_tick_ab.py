"""The CLF-QP tick's compute of two versions (another commit's and today's, or two commits'),
A/B in one process, tick by tick: the robot's evaluation, the walk's contact decision and
swing target, and the QP's assembly.

    python diagrams/studies/zmp_tick_ab.py OLD_COMMIT [--new NEW_COMMIT] [--rounds 3]
        [--seconds 3] [--scenarios zmp_walking stand] [--per-run]

Each version's control/planar_dynamics.py, control/robot_model.py, control/clf_qp.py and
tasks/zmp_tracking.py (OLD_COMMIT's and NEW_COMMIT's by `git show`, NEW by default this
checkout's files) are loaded as modules of their own (`h_old_*`, `h_new_*`); one controller
runs the closed loop (DAQP) and takes one version's pieces on every other tick, the other's on
the rest: that version's RobotModel `evaluate` (on a twin of the controller's model, called as
that version's controller calls it: with `reuse` where it has the flag), its ScheduledContact
(the walk's `decide` and `swing_target`; since 6222b19 the ZMP task's plan is one compiled
call, tick_kernels.walk_plan, on the contact's tables), its `ClfQp.assemble` with its KKT
solve and output-CLF row. Both versions take the same path: each a loaded copy with its own
twin model and contact, through the same dispatch; the rest (the controller shell, the
outputs, the QP solve) is this checkout's for both. An A/A run (the same source both sides:
the tool says so) is flat within noise; before, only the old version went through a twin, and
without `reuse` (a new snapshot a tick: 35-65 us more evaluate, README "Timing"). The shell
must call the pieces as the versions expect: a ScheduledContact from before bf19979 has no
tables for walk_plan, so compare such commits from a worktree of their time (54dd65b is
5f93a78 with this tool's helpers: copy the tool there). Both versions give the same numbers
(their records are the same bits), so the walk is one walk and both versions see the same
states and the same moments of the machine's load; which version takes the even ticks (the
first of each pair) alternates by round. Prints per scenario the medians over rounds of each
version's tick median and 10th percentile and of its pieces (bench/tick.TickProfiler) [us],
with the 1-minute load average.

--per-run: each version for a whole run instead (the two runs of a round in turns, in this
process): its ticks follow its own, as in a plain run (tick by tick, each version's working set
also pays for the other's).
"""

import argparse
import dataclasses
import inspect
import os
import sys
import tempfile
from pathlib import Path

from drake_biped.bench.commit_code import import_source, source_at
from drake_biped.bench.tick import ab_markdown, add_round, profiled, tick_stats, with_solver
from drake_biped.control import clf_qp, robot_model
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController

ROOT = Path(__file__).resolve().parents[2]
# (module name of the copy, path, its imports of the other copies)
MODULES = (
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
# The pieces a version brings: (owner in this checkout, attribute, where in the version's copy)
_METHODS = (
    (clf_qp.ClfQp, "assemble", ("clf_qp", "ClfQp")),
    (clf_qp._KktWorkspace, "solve", ("clf_qp", "_KktWorkspace")),
    (clf_qp.OutputClf, "write", ("clf_qp", "OutputClf")),
)


def sources(commit: str | None) -> dict[str, str]:
    """MODULES' texts at `commit` (None: this checkout's files), by module name."""
    if commit is None:
        return {name: (ROOT / path).read_text() for name, path, _ in MODULES}
    return {name: source_at(commit, path) for name, path, _ in MODULES}


def load_version(texts: dict[str, str], role: str, folder: Path) -> dict:
    """`texts` (`sources`) as modules `h_<role>_<name>`, each importing the same role's copies."""
    modules = {}
    for name, _, imports in MODULES:
        text = texts[name]
        for other in imports:
            text = text.replace(
                f"from {_PACKAGE[other]}.{other} import", f"from h_{role}_{other} import"
            )
        modules[name] = import_source(text, f"h_{role}_{name}", folder)
    return modules


class Version:
    """One version's pieces (`load_version`'s modules): its methods for `_METHODS`, and its
    twins of a controller's model and contact (made on first use, per run)."""

    def __init__(self, modules: dict):
        self.modules = modules
        self.methods = {
            (owner, name): getattr(getattr(modules[module], cls), name)
            for owner, name, (module, cls) in _METHODS
        }
        model_class = modules["robot_model"].RobotModel
        self.reuse = "reuse" in inspect.signature(model_class.evaluate).parameters
        self.model_file, self.twins, self.contacts = None, {}, {}

    def start(self, model_file: str) -> None:
        """A new run's: twins of `model_file`."""
        self.model_file, self.twins, self.contacts = model_file, {}, {}

    def evaluate(self, robot, state, reuse: bool):
        """`robot`'s evaluate by this version: on its twin, as this version's controller
        calls it (`reuse` where the version has the flag)."""
        twin = self.twins.get(id(robot))
        if twin is None:
            twin = self.twins[id(robot)] = self.modules["robot_model"].RobotModel(self.model_file)
        return twin.evaluate(state, reuse) if self.reuse else twin.evaluate(state)

    def contact(self, controller, contact):
        """This version's twin of the task's ScheduledContact `contact`."""
        twin = self.contacts.get(id(contact))
        if twin is None:
            twin = self.contacts[id(contact)] = self.modules["zmp_tracking"].ScheduledContact(
                contact.schedule, contact.switching, controller.robot, controller.config
            )
        return twin


class Versions:
    """Two `Version`s switched tick by tick (`use`), through the same dispatch: `patches` (for
    bench.tick.patched) point this checkout's RobotModel.evaluate and `_METHODS` at the
    current version's."""

    def __init__(self, old: Version, new: Version):
        self.old, self.new = old, new
        self.current = new
        self._contacts = {}  # per task: the task's own ScheduledContact

    def patches(self) -> list[tuple]:
        versions = self

        def evaluate(robot, state, reuse=False):
            return versions.current.evaluate(robot, state, reuse)

        def dispatch(key):
            def method(*args):
                return versions.current.methods[key](*args)

            return method

        return [(robot_model.RobotModel, "evaluate", evaluate)] + [
            (owner, name, dispatch((owner, name))) for owner, name, _ in _METHODS
        ]

    def start(self, model_file: str) -> None:
        self.old.start(model_file)
        self.new.start(model_file)
        self._contacts = {}

    def use(self, old: bool, controller) -> None:
        self.current = self.old if old else self.new
        task = controller.task
        if hasattr(task, "contact"):
            own = self._contacts.setdefault(id(task), task.contact)
            task.contact = self.current.contact(controller, own)


def run(versions: Versions, stem: str, seconds: float, only=None, old_first=True) -> dict:
    """One closed loop, the versions alternating tick by tick, the old one on the even ticks if
    `old_first` else the new one (or `only` the old one, True, or the new one, False): per
    version (present) its ticks' `tick_stats`."""
    scenario = with_solver(load_scenario(ROOT / "diagrams" / f"{stem}.yaml"), "daqp")
    tick, flags = QpController._tick, []
    versions.start(scenario.model)

    def alternating(controller, context, discrete_state):
        old = (len(flags) % 2 == 0) == old_first if only is None else only
        versions.use(old, controller)
        flags.append(old)
        return tick(controller, context, discrete_state)

    with profiled(*versions.patches(), (QpController, "_tick", alternating)) as profiler:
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
    parser.add_argument("--new", default=None, help="a commit (default: this checkout's files)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--scenarios", nargs="+", default=["zmp_walking", "stand"])
    parser.add_argument("--per-run", action="store_true", help="a version per run, not per tick")
    args = parser.parse_args(argv)
    texts = {"old": sources(args.old), "new": sources(args.new)}
    if texts["old"] == texts["new"]:
        print("A/A: both versions the same source (any difference is noise)", flush=True)
    with tempfile.TemporaryDirectory() as folder:
        versions = Versions(
            *(Version(load_version(texts[role], role, Path(folder))) for role in ("old", "new"))
        )
        results, loads = {s: {"old": [], "new": []} for s in args.scenarios}, []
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
                add_round(results, k, stem, row)
    new = args.new or "this checkout"
    print(
        f"\n{args.old} (old) / {new} (new); 1-minute load average {min(loads):.1f} to "
        f"{max(loads):.1f}; DAQP; old / new [us], the median over {args.rounds} rounds of each "
        f"version's median (and 10th percentile)\n"
    )
    print(ab_markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
