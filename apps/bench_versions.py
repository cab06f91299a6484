"""Tick times of two versions of the code, run back to back in alternation (a shared machine
is noisy: alternating puts both versions in the same time windows).

python apps/bench_versions.py OLD_ROOT NEW_ROOT [--rounds 3] [--duration 3]
    [--scenarios stand zmp_walking unified_qp] [--output results/bench_versions]
    [--loop N | --same N]

OLD_ROOT, NEW_ROOT: source trees of the two versions (e.g. `git archive <commit> | tar -x -C
OLD_ROOT`), each with drake_biped/ and diagrams/. Each round runs every scenario's first
`duration` s with each version (drake_biped.bench.controllers.timing_row, figures off) in a
fresh interpreter; prints each run and the median over rounds of the controller's tick median,
tick 10th percentile and QP-solve median per version [us].
"""

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from drake_biped import cli
from drake_biped.bench.tick import fixed_input_context

_RUN = """
import json, sys
from pathlib import Path
try:
    from drake_biped.bench.controllers import timing_row
except ImportError:  # a version before the package layout of issue 9
    from drake_biped.bench_controllers import timing_row
from drake_biped.scenario import load_scenario
root, name, duration, folder = sys.argv[1], sys.argv[2], float(sys.argv[3]), Path(sys.argv[4])
row = timing_row(name, load_scenario(Path(root) / "diagrams" / f"{name}.yaml"), duration, folder)
print("ROW " + json.dumps(row))
"""

# The tick alone in a tight loop on fixed inputs (both versions' port names): the controller's
# own cost without the contact solver in between (README "Timing": 2-4 times less than in the
# closed loop), at t = 0.5 s (double support) and 2.0 s (single support, left stance). It is
# the 10th percentile of the ticks' wall times (the first tenth left out as warm-up): on a
# shared machine other processes only ever add time, so a low percentile is the stable one.
_LOOP = """
import json, sys, time
import numpy as np
from pathlib import Path
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario
root, name, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
built = build_diagram(load_scenario(Path(root) / "diagrams" / f"{name}.yaml"))
out = {}
for t in (0.5, 2.0):
    c, ctx = fixed_input_context(built, t)
    times = []
    for _ in range(n):
        ctx.SetTime(t)  # invalidates the cached update: every Eval recomputes the tick
        start = time.perf_counter()
        c.EvalUniquePeriodicDiscreteUpdate(ctx)
        times.append(time.perf_counter() - start)
    out[str(t)] = 1e6 * float(np.percentile(times[n // 10 :], 10))
print("ROW " + json.dumps(out))
"""
# The one fixed-input context of the bench (drake_biped/bench/tick.py), as source: the snippets
# run against other versions of the package, which may not have it.
_LOOP = inspect.getsource(fixed_input_context) + _LOOP


# Both versions in one interpreter, their ticks interleaved on fixed inputs: the steadiest
# comparison on a shared machine (no process-to-process differences). The old tree's package
# is imported under another name (a renamed copy, drake_biped_old).
_SAME = """
import json, sys, time
import numpy as np
old_copy, new_root, name, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
sys.path.insert(0, old_copy)
from drake_biped_old.diagram import build_diagram as build_old
from drake_biped_old.scenario import load_scenario as load_old
from drake_biped.diagram import build_diagram as build_new
from drake_biped.scenario import load_scenario as load_new
out = {}
for t in (0.5, 2.0):
    pairs = []
    for build, load, root in ((build_old, load_old, old_copy), (build_new, load_new, new_root)):
        c, ctx = fixed_input_context(build(load(f"{root}/diagrams/{name}.yaml")), 0.0)
        pairs.append((c, ctx, []))
    for k in range(n):
        for c, ctx, times in pairs if k % 2 else pairs[::-1]:
            ctx.SetTime(t)
            start = time.perf_counter()
            c.EvalUniquePeriodicDiscreteUpdate(ctx)
            times.append(time.perf_counter() - start)
    out[str(t)] = [1e6 * float(np.percentile(p[2][n // 10 :], 10)) for p in pairs]
print("ROW " + json.dumps(out))
"""
_SAME = inspect.getsource(fixed_input_context) + _SAME


def renamed_copy(root: Path, folder: Path) -> Path:
    """A copy of `root` whose package is drake_biped_old (imports rewritten), models and
    diagrams beside it; returns the folder for sys.path."""
    import re
    import shutil

    if folder.exists():
        shutil.rmtree(folder)
    shutil.copytree(root / "drake_biped", folder / "drake_biped_old")
    for sub in ("models", "diagrams"):
        shutil.copytree(root / sub, folder / sub)
    for path in (folder / "drake_biped_old").rglob("*.py"):
        text = path.read_text()
        text = re.sub(r"\bdrake_biped\.", "drake_biped_old.", text)
        path.write_text(text.replace("from drake_biped import", "from drake_biped_old import"))
    return folder


def same_process_bench(args) -> int:
    """The 10th-percentile tick [us] of both versions, interleaved in one interpreter."""
    copy = renamed_copy(args.old.resolve(), (args.output / "old_renamed").resolve())
    env = {**os.environ, "PYTHONPATH": str(args.new.resolve())}
    print("| scenario | t [s] | old tick [us] | new tick [us] |\n|---|---|---|---|")
    for name in args.scenarios:
        cmd = [
            sys.executable,
            "-c",
            _SAME,
            str(copy),
            str(args.new.resolve()),
            name,
            str(args.same),
        ]
        out = subprocess.run(
            cmd, env=env, cwd=args.new.resolve(), capture_output=True, text=True, check=True
        ).stdout
        row = json.loads(next(line[4:] for line in out.splitlines() if line.startswith("ROW ")))
        for t, (old, new) in row.items():
            print(f"| {name} | {t} | {old:.0f} | {new:.0f} |", flush=True)
    return 0


def run_loop(root: Path, name: str, n: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(root)}
    args = [sys.executable, "-c", _LOOP, str(root), name, str(n)]
    # cwd = root: `python -c` puts the working directory first on sys.path.
    out = subprocess.run(args, env=env, cwd=root, capture_output=True, text=True, check=True).stdout
    return json.loads(next(line[4:] for line in out.splitlines() if line.startswith("ROW ")))


def tick_p10(folder: Path) -> float:
    """The 10th percentile of a run's controller ticks [us], from its log (both log formats):
    other processes only ever add time, so a low percentile compares versions more steadily
    than the median on a shared machine."""
    with np.load(folder / "log.npz") as log:
        names = [str(n) for n in log["diagnostics_names"]]
        ticks = log["diagnostics"][1:, names.index("tick_time")]
    return 1e6 * float(np.percentile(ticks, 10))


def run_one(root: Path, name: str, duration: float, folder: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(root)}
    args = [sys.executable, "-c", _RUN, str(root), name, str(duration), str(folder)]
    # cwd = root: `python -c` puts the working directory first on sys.path.
    out = subprocess.run(args, env=env, cwd=root, capture_output=True, text=True, check=True).stdout
    return json.loads(next(line[4:] for line in out.splitlines() if line.startswith("ROW ")))


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--scenarios", nargs="+", default=["stand", "zmp_walking", "unified_qp"])
    parser.add_argument("--output", type=Path, default=Path("results/bench_versions"))
    parser.add_argument("--loop", type=int, help="instead: N ticks in a tight loop, fixed inputs")
    parser.add_argument(
        "--same", type=int, help="instead: N ticks of each version interleaved in one interpreter"
    )
    args = parser.parse_args(argv)
    if args.loop:
        return loop_bench(args)
    if args.same:
        return same_process_bench(args)
    rows = {(v, s): [] for v in ("old", "new") for s in args.scenarios}
    for k in range(args.rounds):
        for name in args.scenarios:
            # Alternate which version goes first, so neither always runs after the other.
            order = ("old", "new") if k % 2 == 0 else ("new", "old")
            for version in order:
                root = args.old if version == "old" else args.new
                folder = (args.output / f"{version}_{name}_{k}").resolve()
                row = run_one(root.resolve(), name, args.duration, folder)
                row["tick_p10_us"] = tick_p10(folder)
                rows[(version, name)].append(row)
                print(
                    f"round {k} {name:>12} {version}: tick median {row['tick_median_us']:6.0f}"
                    f" us, p10 {row['tick_p10_us']:6.0f} us, QP {row['qp_solve_median_us']:5.0f}"
                    f" us, failures {row['qp_failures']}",
                    flush=True,
                )
    print(
        "\n| scenario | tick median old / new [us] | tick p10 old / new [us] "
        "| QP solve median old / new [us] |\n|---|---|---|---|"
    )
    keys = ("tick_median_us", "tick_p10_us", "qp_solve_median_us")
    for name in args.scenarios:
        med = {
            (v, key): float(np.median([r[key] for r in rows[(v, name)]]))
            for v in ("old", "new")
            for key in keys
        }
        cells = [f"{med['old', key]:.0f} / {med['new', key]:.0f}" for key in keys]
        print(f"| {name} | " + " | ".join(cells) + " |")
    return 0


def loop_bench(args) -> int:
    """The 10th-percentile tick [us] on fixed inputs, per version, scenario and support phase."""
    found = {}
    for k in range(args.rounds):
        for name in args.scenarios:
            order = ("old", "new") if k % 2 == 0 else ("new", "old")
            for version in order:
                root = args.old if version == "old" else args.new
                row = run_loop(root.resolve(), name, args.loop)
                found.setdefault((version, name), []).append(row)
                print(f"round {k} {name:>12} {version}: {row}", flush=True)
    print("\n| scenario | t [s] | old tick [us] | new tick [us] |\n|---|---|---|---|")
    for name in args.scenarios:
        for t in ("0.5", "2.0"):
            old, new = (float(np.median([r[t] for r in found[(v, name)]])) for v in ("old", "new"))
            print(f"| {name} | {t} | {old:.0f} | {new:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
