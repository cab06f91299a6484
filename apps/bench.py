"""Benchmarks: controller tick and QP solve times, real-time factors, MPC solve times.

    python apps/bench.py [--duration S] [--output DIR] [--skip-mpc] [--skip-unified]
    python apps/bench.py --ticks [--scale F] [--readme README.md]
        [--controllers stand zmp_walking ...] [--backends daqp clarabel ...]
    python apps/bench.py --ticks --from DIR/ticks.json [--readme README.md]
    python apps/bench.py --loop [--duration S]

Prints tables and writes bench.json. Timing lives here, never in tests. --ticks: every
controller with every QP backend, the tick's breakdown in the closed loop and a tight loop
(drake_biped/bench/tick.py), saved as ticks.json and drawn as ticks.png (bench/timing_figure.py);
--readme writes that table into the README's timing section and the figure to
docs/figures/timing.png beside it; --from renders a saved run's ticks.json again, unmeasured.
--loop: the loop outside the tick per plant step (the sensors, planner, push injector, run
monitor, the rest), each walk with DAQP (drake_biped/bench/loop.py); the same before and after
the loop was made cheaper, A/B: diagrams/studies/loop_ab.py.
"""

import json
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.bench.controllers import bench_solvers, bench_unified_qp


def print_table(title: str, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(rows[0])
    print(f"\n{title}")
    print(" | ".join(keys))
    print(" | ".join("---" for _ in keys))
    for row in rows:
        print(" | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row.values()))


def _chosen(parser, option: str, names, choices, name_of) -> tuple:
    """The `choices` whose name is in `names` (all for None), in the bench's order; an unknown
    name is a usage error naming the valid ones."""
    if names is None:
        return tuple(choices)
    valid = [name_of(c) for c in choices]
    unknown = [n for n in names if n not in valid]
    if unknown:
        parser.error(f"{option}: unknown {', '.join(unknown)} (choose from {', '.join(valid)})")
    return tuple(c for c in choices if name_of(c) in names)


def _saved_report(parser, path: Path) -> dict:
    """A saved --ticks run (its ticks.json), with the command that measured it."""
    if not path.is_file():
        parser.error(f"--from: no file {path}")
    report = json.loads(path.read_text())
    missing = {"command", "backends", "ticks"} - set(report)
    if missing:
        parser.error(f"--from: {path} is not a --ticks run's ticks.json (no {sorted(missing)})")
    return report


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--output", type=Path, default=Path("results/bench"))
    parser.add_argument("--skip-mpc", action="store_true", help="skip the LIPM-MPC solve times")
    parser.add_argument("--skip-unified", action="store_true", help="skip the unified QP")
    parser.add_argument("--ticks", action="store_true", help="the tick breakdown per backend")
    parser.add_argument("--scale", type=float, default=1.0, help="--ticks: simulated time x F")
    parser.add_argument("--readme", type=Path, help="--ticks: write the README's timing section")
    parser.add_argument("--loop", action="store_true", help="the loop outside the tick, per step")
    parser.add_argument(
        "--controllers", nargs="+", metavar="SCENARIO", help="--ticks: these runs only (stems)"
    )
    parser.add_argument("--backends", nargs="+", metavar="SOLVER", help="--ticks: these only")
    parser.add_argument(
        "--from", dest="saved", type=Path, metavar="JSON", help="--ticks: a saved run's ticks.json"
    )
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    if args.loop:
        from drake_biped.bench.loop import bench_loop

        rows = bench_loop(args.duration)
        print_table("The loop outside the tick [us per plant step], DAQP", rows)
        (args.output / "loop.json").write_text(json.dumps(rows, indent=2) + "\n")
        return 0
    if args.ticks:
        from drake_biped.bench.qp_backends import SNAPSHOT_FILE, compare_backends, load_qps
        from drake_biped.bench.tick import (
            BACKENDS,
            TICK_BENCH,
            bench_ticks,
            replace_section,
            timing_markdown,
        )
        from drake_biped.bench.timing_figure import plot_ticks

        runs = _chosen(parser, "--controllers", args.controllers, TICK_BENCH, lambda r: r[1])
        backends = _chosen(parser, "--backends", args.backends, BACKENDS, lambda b: b)
        if args.readme is not None and (args.controllers or args.backends):
            parser.error("--readme writes the whole table: drop --controllers/--backends")
        if args.saved is not None:
            if args.controllers or args.backends:
                parser.error("--from renders the saved run whole: drop --controllers/--backends")
            report = _saved_report(parser, args.saved)
        else:
            scale = f" --scale {args.scale:g}" if args.scale != 1.0 else ""
            report = {
                "command": f"python apps/bench.py --ticks{scale} --readme README.md",
                "backends": compare_backends(load_qps(SNAPSHOT_FILE)),
                "ticks": bench_ticks(runs, backends, args.output / "ticks", scale=args.scale),
            }
            (args.output / "ticks.json").write_text(json.dumps(report, indent=2) + "\n")
        rows, command = report["ticks"], report["command"]
        table = timing_markdown(rows, command, report["backends"])
        print(table)
        plot_ticks(rows, args.output / "ticks.png", title=command)
        if args.readme is not None:
            args.readme.write_text(replace_section(args.readme.read_text(), table))
            plot_ticks(rows, args.readme.parent / "docs" / "figures" / "timing.png", command)
        return 0
    report = {"solvers": bench_solvers(duration=args.duration, output=args.output)}
    print_table("Controllers in the contact simulation, per QP solver", report["solvers"])
    if not args.skip_unified:
        report["unified"] = bench_unified_qp(args.duration, args.output)
        print_table("Unified QP against the separate MPC + CLF-QP (Clarabel)", report["unified"])
    if not args.skip_mpc:
        from drake_biped.bench.lipm import bench_lipm_mpc

        report["lipm_mpc"] = bench_lipm_mpc()
        print_table("LIPM-MPC solve times", report["lipm_mpc"])
    (args.output / "bench.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"\nwrote {args.output / 'bench.json'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
