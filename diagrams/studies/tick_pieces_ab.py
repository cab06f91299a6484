"""The tick's breakdown (evaluate, assemble, update, solve, bookkeeping) of two versions of the
code, A/B: each version's own TickProfiler (drake_biped/bench/tick.py) in a fresh interpreter,
the versions alternating run by run, so both share the machine's load.

    python diagrams/studies/tick_pieces_ab.py OLD_ROOT [NEW_ROOT] [--rounds 3] [--ticks 3000]
        [--scale 0.1] [--scenarios stand zmp_walking ...] [--backend daqp]

OLD_ROOT, NEW_ROOT (default: this checkout): source trees with drake_biped/ and diagrams/
(e.g. `git archive <commit> | tar -x -C OLD_ROOT`). Per round and scenario, each version once:
the tight loop (`--ticks` ticks on fixed inputs at t = 0.5 s, as bench.tick.tight_loop) and,
unless --scale 0, the closed loop (the scenario simulated for bench.tick.TICK_BENCH's time x
`--scale`, figures off), each under that version's TickProfiler. Prints per scenario and piece
the median over rounds of each run's median and of its 10th percentile [us], old / new.
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

# Run on each root's own package, so self-contained: its `stats` is bench.tick.tick_stats's
# arithmetic written out (a root from before tick_stats has only TickProfiler and PIECES).
_RUN = """
import dataclasses, json, sys
from pathlib import Path
import numpy as np
from drake_biped.bench.tick import PIECES, TICK_BENCH, TickProfiler, with_solver
from drake_biped.bench.tick import fixed_input_context
from drake_biped.diagram import build_diagram
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
root, stem, backend = sys.argv[1], sys.argv[2], sys.argv[5]
ticks, scale = int(sys.argv[3]), float(sys.argv[4])
scenario = with_solver(load_scenario(Path(root) / "diagrams" / f"{stem}.yaml"), backend)

def stats(profiler, skip):
    rows = profiler.ticks[skip:]
    times = {"tick": np.array([r["tick"] for r in rows])}
    times |= {piece: np.array([r[piece] for r in rows]) for piece in PIECES}
    times["bookkeeping"] = times["tick"] - sum(times[piece] for piece in PIECES)
    out = {}
    for name, values in times.items():
        out[f"{name}_median_us"] = 1e6 * float(np.median(values))
        out[f"{name}_p10_us"] = 1e6 * float(np.percentile(values, 10))
    return out

with TickProfiler() as profiler:
    c, ctx = fixed_input_context(build_diagram(scenario), 0.5)
    for _ in range(ticks):
        ctx.SetTime(0.5)  # invalidates the cached update: every Eval recomputes the tick
        c.EvalUniquePeriodicDiscreteUpdate(ctx)
row = {f"tight_{k}": v for k, v in stats(profiler, ticks // 10).items()}
if scale > 0:
    duration = dict((s, d) for _, s, d in TICK_BENCH).get(stem, 2.0) * scale
    with TickProfiler() as profiler:
        simulate(dataclasses.replace(scenario, duration=duration), progress=False)
    row |= {f"closed_{k}": v for k, v in stats(profiler, 1).items()}
print("ROW " + json.dumps(row))
"""
PIECES = ("tick", "evaluate", "assemble", "update", "solve", "bookkeeping")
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
        f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}; {args.backend}; per "
        f"piece old / new [us], the median over {args.rounds} rounds of each run's median "
        "(and of its 10th percentile: other jobs only ever add time)\n"
    )
    print("| scenario | loop | statistic | " + " | ".join(PIECES) + " |")
    print("|---|---|---|" + "---|" * len(PIECES))
    for stem in args.scenarios:
        for loop in loops:
            for stat in ("median", "p10"):
                cells = []
                for piece in PIECES:
                    key = f"{loop}_{piece}_{stat}_us"
                    old, new = (float(np.median([r[key] for r in rows[(v, stem)]])) for v in roots)
                    cells.append(f"{old:.0f} / {new:.0f}")
                print(f"| {stem} | {loop} | {stat} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
