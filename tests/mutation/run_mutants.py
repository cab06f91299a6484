"""Mutation testing of the ZMP half: applies each mutant of mutants.py alone to a COPY of the
repository and runs the fast test suite there; a mutant is killed when a test fails.

    python tests/mutation/run_mutants.py --copy /tmp/mut-x [--rev HEAD]
        [--set issue|new|session|compiled|kernels|session2|session3] [--only id ...] [--first-only]

--copy is a folder for a git worktree of --rev (created if missing; the shared checkout is never
mutated). Per mutant the test files most likely to kill it run first (stop at the first failure),
then, if it survived, the whole fast suite (not with --first-only: those files alone, and the
unmutated copy checked on them alone). Prints one line per mutant and the score; writes
mutation_results_<set>.json in the copy. docs/mutation.md has the scores.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from mutants import (  # noqa: E402
    COMPILED_MUTANTS,
    KERNEL_MUTANTS,
    MUTANTS,
    NEW_MUTANTS,
    SESSION2_MUTANTS,
    SESSION3_MUTANTS,
    SESSION_MUTANTS,
)

REPO = Path(__file__).resolve().parents[2]
# The tests to try first, by the mutated file's name.
FIRST = {
    "clf.py": ["tests/test_clf.py", "tests/test_clf_qp.py"],
    "clf_qp.py": ["tests/test_clf_qp.py", "tests/test_qp_controller.py"],
    # the compiled core and its glue: the QP data of recorded ticks, DAQP's call and scaling
    "compiled.py": [
        "tests/test_compiled.py",
        "tests/test_compiled_mutants.py",
        "tests/test_tick_reference.py",
        "tests/test_qp_backends.py",
        "tests/test_lean_tick_mutants.py",
    ],
    "qp.py": [
        "tests/test_qp_backends.py",
        "tests/test_qp.py",
        "tests/test_compiled.py",
        "tests/test_compiled_mutants.py",
    ],
    "lipm.py": ["tests/test_lipm.py"],
    "lipm_mpc_problem.py": ["tests/test_lipm_mpc.py", "tests/test_unified_grid.py"],
    "lipm_mpc.py": ["tests/test_lipm_mpc.py"],
    "unified_qp.py": ["tests/test_unified_qp.py"],
    "compiled_unified.py": ["tests/test_unified_incremental.py", "tests/test_unified_qp.py"],
    "metrics.py": ["tests/test_metrics.py"],
    "scenario.py": ["tests/test_scenario.py"],
    "contact_mode.py": ["tests/test_contact_mode.py"],
    "compare.py": ["tests/test_compare.py"],
    "registry.py": ["tests/test_scenario.py"],
    "stand.py": ["tests/test_qp_controller.py"],
    "outputs.py": ["tests/test_outputs.py", "tests/test_clf_qp.py"],
    "robot_model.py": ["tests/test_outputs.py"],
    "lipm_mpc_planner.py": ["tests/test_lipm_mpc_planner.py"],
    "foot_wrench_sensor.py": ["tests/test_diagram.py"],
    "run.py": ["tests/test_run_monitor.py", "tests/test_sweep.py", "tests/test_live.py"],
    "sweep.py": ["tests/test_run_monitor.py", "tests/test_sweep.py"],
    "push_bisection.py": ["tests/test_run_monitor.py", "tests/test_push_compare_bisection.py"],
    "run_agreement.py": ["tests/test_run_agreement.py"],
    "figures.py": ["tests/test_figures.py"],
    # today's kernels (by path where a file name is shared: human_inspired/compiled.py)
    "planar_dynamics.py": ["tests/test_planar_dynamics.py"],
    "drake_biped/human_inspired/compiled.py": [
        "tests/test_human_compiled.py",
        "tests/test_angular_momentum.py",
    ],
    "tick_kernels.py": ["tests/test_tick_kernels.py"],
    # this session's (session2): by path, the tests of the new code first
    "drake_biped/control/robot_model.py": [
        "tests/test_planar_dynamics.py",
        "tests/test_outputs.py",
    ],
    "drake_biped/control/compiled_unified.py": [
        "tests/test_unified_grid.py",
        "tests/test_unified_incremental.py",
        "tests/test_unified_qp.py",
    ],
    "drake_biped/control/unified_qp.py": ["tests/test_unified_grid.py", "tests/test_unified_qp.py"],
    "qp_controller.py": [
        "tests/test_qp_controller.py",
        "tests/test_run_monitor.py",
        "tests/test_unified_zmp_task.py",
        "tests/test_human_compiled.py",
        "tests/test_session_mutants_2.py",
    ],
    "human_walking.py": [
        "tests/test_human_walking.py",
        "tests/test_human_compiled.py",
        "tests/test_session_mutants_2.py",
    ],
    "drake_biped/systems/lipm_mpc_planner.py": [
        "tests/test_lipm_mpc_planner.py",
        "tests/test_planner_velocity_filter.py",
        "tests/test_diagram.py",
    ],
}
FIRST["scenario.py"] = FIRST["scenario.py"] + ["tests/test_fuzz_scenarios.py"]
FIRST["clf_qp.py"] = FIRST["clf_qp.py"] + FIRST["compiled.py"][:3]
# session2's survivors' tests (tests/test_session_mutants_2.py) after the files' own, by path
for _path in ("control/qp.py", "control/clf_qp.py", "run.py"):
    FIRST["drake_biped/" + _path] = FIRST[Path(_path).name] + ["tests/test_session_mutants_2.py"]
# session3's files (this session's new code): their tests, then tests/test_session_mutants_3.py
_S3 = "tests/test_session_mutants_3.py"
FIRST["drake_biped/systems/plan_log.py"] = [
    "tests/test_lipm_mpc_planner.py",
    "tests/test_planner_plan_port.py",
    "tests/test_loop_logging.py",
    _S3,
]
FIRST["drake_biped/systems/lipm_mpc_planner.py"] += ["tests/test_planner_plan_port.py", _S3]
FIRST["drake_biped/diagram.py"] = ["tests/test_diagram.py", "tests/test_loop_logging.py", _S3]
FIRST["drake_biped/control/qp.py"] = FIRST["drake_biped/control/qp.py"] + [_S3]
FIRST["drake_biped/bench/tick.py"] = [
    "tests/test_bench_tick_ab.py",
    "tests/test_bench_tick.py",
    _S3,
]
_TICK = ["tests/test_tick_reference.py", "tests/test_qp_controller.py", "tests/test_standing.py"]
FIRST["drake_biped/control/tick_kernels.py"] = ["tests/test_tick_kernels.py", *_TICK, _S3]
FIRST["drake_biped/tasks/zmp_tracking.py"] = ["tests/test_tick_kernels.py", *_TICK, _S3]
FIRST["drake_biped/tasks/stand.py"] = [*_TICK, _S3]
FIRST["drake_biped/systems/qp_controller.py"] = FIRST["qp_controller.py"] + [*_TICK, _S3]
FIRST["drake_biped/tasks/base.py"] = ["tests/test_qp_controller.py", *_TICK[:1], _S3]
FIRST["drake_biped/systems/foot_wrench_sensor.py"] = [
    "tests/test_foot_wrench_moments.py",
    "tests/test_sensors.py",
    "tests/test_diagram.py",
    _S3,
]
SETS = {
    "issue": MUTANTS,
    "new": NEW_MUTANTS,
    "session": SESSION_MUTANTS,
    "compiled": COMPILED_MUTANTS,
    "kernels": KERNEL_MUTANTS,
    "session2": SESSION2_MUTANTS,
    "session3": SESSION3_MUTANTS,
}


def _pytest(copy: Path, python: str, args: list[str]) -> bool:
    """True when every selected test passes."""
    cmd = [python, "-m", "pytest", "-x", "-q", "-m", "not slow", "-p", "no:cacheprovider", *args]
    return subprocess.run(cmd, cwd=copy, capture_output=True).returncode == 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copy", required=True, type=Path)
    parser.add_argument("--rev", default="HEAD")
    parser.add_argument("--only", nargs="*")
    parser.add_argument("--set", choices=tuple(SETS), default="issue", help="which list")
    parser.add_argument("--first-only", action="store_true", help="the likeliest tests alone")
    args = parser.parse_args()
    copy = args.copy.resolve()
    if copy == REPO or REPO in copy.parents:
        sys.exit("--copy must lie outside the repository")
    if not copy.exists():
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(copy), args.rev], cwd=REPO, check=True
        )
    python = sys.executable
    where = subprocess.run(
        [python, "-c", "import drake_biped; print(drake_biped.__file__)"],
        cwd=copy,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    if not where.startswith(str(copy)):
        sys.exit(f"the copy imports drake_biped from {where}, not from {copy}")
    chosen = [m for m in SETS[args.set] if not args.only or m[0] in args.only]

    def first_of(file: str) -> list[str]:
        first = FIRST.get(file) or FIRST.get(Path(file).name, [])
        return [f for f in first if (copy / f).exists()]

    baseline = sorted({f for _, file, _, _ in chosen for f in first_of(file)})
    if not _pytest(copy, python, baseline if args.first_only else []):
        sys.exit("the unmutated copy fails its fast tests")
    results = {}
    for mid, file, subs, what in chosen:
        path = copy / file
        original = path.read_text()
        applied = next(((a, b) for a, b in subs if original.count(a) == 1), None)
        if applied is None:
            results[mid] = "n/a"
            print(f"{mid:32s} n/a", flush=True)
            continue
        start = time.perf_counter()
        path.write_text(original.replace(*applied))
        try:
            first = first_of(file)
            survived = not first or _pytest(copy, python, first)
            if survived and not args.first_only:
                survived = _pytest(copy, python, [])
        finally:
            path.write_text(original)
        results[mid] = "survived" if survived else "killed"
        print(
            f"{mid:32s} {results[mid]:9s} {time.perf_counter() - start:5.1f} s  {what}", flush=True
        )
    scored = [r for r in results.values() if r != "n/a"]
    killed = scored.count("killed")
    print(f"killed {killed} of {len(scored)} ({100 * killed / max(len(scored), 1):.1f} %)")
    (copy / f"mutation_results_{args.set}.json").write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
