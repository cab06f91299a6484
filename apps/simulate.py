"""Runs any scenario and writes its record.

python apps/simulate.py --scenario diagrams/stand.yaml [--output DIR]
    [--visualize meshcat|meldis|none] [--duration S]
"""

import dataclasses
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.diagram import VISUALIZE_CHOICES
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario, validate


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", required=True, help="a scenario YAML file (diagrams/)")
    parser.add_argument("--output", type=Path, help="run directory (default results/<name>/)")
    parser.add_argument("--visualize", choices=VISUALIZE_CHOICES, default="none")
    parser.add_argument("--duration", type=float, help="override the scenario's duration [s]")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    if args.duration is not None:
        scenario = validate(dataclasses.replace(scenario, duration=args.duration), "--duration")
    output = args.output or Path("results") / scenario.name

    meshcat = None
    if args.visualize == "meshcat":
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    elif args.visualize == "meldis":
        print("Publishing LCM: run `python -m pydrake.visualization.meldis` to watch.", flush=True)

    print(f"Simulating {scenario.name} for {scenario.duration} s ...", file=sys.stderr)
    result = run_scenario(scenario, output, visualize=args.visualize, meshcat=meshcat)
    s = result.summary
    print(
        f"{scenario.name}: fell={s['fell']} sim {s['sim_time_s']:.2f} s "
        f"in {s['wall_time_s']:.2f} s (real-time factor {s['real_time_factor']:.2f}), "
        f"tick median {s['tick_median_us']:.0f} us, "
        f"QP failures {s['qp_failures']}"
    )
    print(f"Results in {result.output_dir.resolve()}")
    return 1 if s["fell"] else 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
