"""The tick's breakdown (evaluate, assemble, update, solve, bookkeeping) of two versions of the
code, A/B: each version's own TickProfiler (drake_biped/bench/tick.py) in a fresh interpreter,
the versions alternating run by run, so both share the machine's load.

    python diagrams/studies/tick_pieces_ab.py OLD_ROOT [NEW_ROOT] [--rounds 3] [--ticks 3000]
        [--scale 0.1] [--scenarios stand zmp_walking ...] [--backend daqp]

OLD_ROOT, NEW_ROOT (default: this checkout): source trees with drake_biped/ and diagrams/
(e.g. `git archive <commit> | tar -x -C OLD_ROOT`). Per round and scenario: the tight loop
(`tight_loop`, `--ticks` ticks on fixed inputs) and, unless --scale 0, the closed loop
(`closed_loop`, bench.tick.TICK_BENCH's simulated time x `--scale`), each version once. Prints
per scenario and piece the median over rounds of each run's median [us], old / new.
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

_RUN = """
import json, sys
from pathlib import Path
from drake_biped.bench.tick import TICK_BENCH, closed_loop, tight_loop, with_solver
from drake_biped.scenario import load_scenario
root, stem, backend = sys.argv[1], sys.argv[2], sys.argv[5]
ticks, scale = int(sys.argv[3]), float(sys.argv[4])
scenario = with_solver(load_scenario(Path(root) / "diagrams" / f"{stem}.yaml"), backend)
row = {f"tight_{k}": v for k, v in tight_loop(scenario, ticks).items()}
if scale > 0:
    duration = dict((s, d) for _, s, d in TICK_BENCH).get(stem, 2.0) * scale
    row |= {f"closed_{k}": v for k, v in closed_loop(scenario, duration).items()}
print("ROW " + json.dumps(row))
"""
PIECES = ("tick_median", "evaluate", "assemble", "update", "solve", "bookkeeping")
SCENARIOS = ("stand", "zmp_walking", "unified_qp", "human_walking", "nominal_clf_k_qp")


def run(root: Path, stem: str, ticks: int, scale: float, backend: str) -> dict:
    env = {**os.environ, "PYTHONPATH": str(root)}
    cmd = [sys.executable, "-c", _RUN, str(root), stem, str(ticks), str(scale), backend]
    # cwd = root: `python -c` puts the working directory first on sys.path.
    out = subprocess.run(cmd, env=env, cwd=root, capture_output=True, text=True, check=True).stdout
    return json.loads(next(line[4:] for line in out.splitlines() if line.startswith("ROW ")))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path, nargs="?", default=Path("."))
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--scale", type=float, default=0.1)
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    parser.add_argument("--backend", default="daqp")
    args = parser.parse_args(argv)
    roots = {"old": args.old.resolve(), "new": args.new.resolve()}
    rows = {(v, s): [] for v in roots for s in args.scenarios}
    loads = []
    for k in range(args.rounds):
        for stem in args.scenarios:
            loads.append(os.getloadavg()[0])
            for version in ("old", "new") if k % 2 == 0 else ("new", "old"):
                row = run(roots[version], stem, args.ticks, args.scale, args.backend)
                rows[(version, stem)].append(row)
                print(
                    f"round {k} {stem:>16} {version}: tight {row['tight_tick_median_us']:5.0f}"
                    + (f" closed {row['closed_tick_median_us']:5.0f}" if args.scale > 0 else "")
                    + " us",
                    flush=True,
                )
    loops = ("tight", "closed") if args.scale > 0 else ("tight",)
    print(
        f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}; medians over "
        f"{args.rounds} rounds of each run's median [us], old / new ({args.backend})\n"
    )
    print("| scenario | loop | " + " | ".join(PIECES) + " |")
    print("|---|---|" + "---|" * len(PIECES))
    for stem in args.scenarios:
        for loop in loops:
            cells = []
            for piece in PIECES:
                key = f"{loop}_{piece}_us"
                old, new = (float(np.median([r[key] for r in rows[(v, stem)]])) for v in roots)
                cells.append(f"{old:.0f} / {new:.0f}")
            print(f"| {stem} | {loop} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
