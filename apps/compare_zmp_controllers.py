"""Separate LIPM-MPC + CLF-QP against the unified QP (eq. 37), with and without terminal COM
constraints: three walks, a table and side-by-side figures (the chapter's Figs. 1-3).

    python apps/compare_zmp_controllers.py [--output DIR] [--steps N] [--duration S] [--reuse]

Each scenario runs through drake_biped.run.simulate into DIR/<scenario>/; DIR gets comparison.md,
comparison.csv and compare_*.png. --reuse tabulates existing run folders without simulating.
"""

import dataclasses
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis.compare import comparison_row, load_run, markdown_table, write_tables
from drake_biped.analysis.compare_figures import save_comparison_figures
from drake_biped.bench.controllers import UNIFIED_BENCH
from drake_biped.plant import make_control_plant
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario

RUNS = UNIFIED_BENCH  # (label, scenario file): the separate controller first


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("results/compare_zmp"))
    parser.add_argument("--steps", type=int, help="override gait.num_steps of every scenario")
    parser.add_argument("--duration", type=float, help="override every scenario's duration [s]")
    parser.add_argument("--reuse", action="store_true", help="tabulate existing runs only")
    args = parser.parse_args(argv)
    runs = []
    for label, path in RUNS:
        scenario = load_scenario(path)
        if args.steps is not None:
            scenario = dataclasses.replace(
                scenario,
                task=dataclasses.replace(
                    scenario.task,
                    gait=dataclasses.replace(scenario.task.gait, num_steps=args.steps),
                ),
            )
        if args.duration is not None:
            scenario = dataclasses.replace(scenario, duration=args.duration)
        folder = args.output / scenario.name
        if not args.reuse:
            print(f"{label}: {path} for {scenario.duration} s -> {folder}", file=sys.stderr)
            run_scenario(scenario, folder)
        runs.append(load_run(folder, label))
    rows = [comparison_row(run) for run in runs]
    md, csv_path = write_tables(rows, args.output)
    plant = make_control_plant(load_scenario(RUNS[0][1]).model)
    limit = load_scenario(RUNS[0][1]).controller.qp.torque_limit
    figures = save_comparison_figures(runs, plant, args.output, limit)
    print(markdown_table(rows))
    for path in (md, csv_path, *figures):
        print(f"wrote {path}", file=sys.stderr)
    return 1 if any(row["fell"] for row in rows) else 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
