"""Runs (or reads) a human-inspired walk and writes its measures and figures.

python apps/human_walking_figures.py [--scenario diagrams/human_walking.yaml] [--output DIR]
    [--record RUN_DIR] [--visualize meshcat|none] [--window T0 T1]

Simulates the scenario into --output (default results/<scenario name>; the run's ordinary
record: log.npz, summary.json, meshcat.html with --visualize meshcat), or reads the saved
record of --record, then writes human_walking.json (steps, QP failures, speed against v_hip,
touchdown-state differences k+1 and k+2 after step 5, stance slip and tilt, steady-state RMS of
every output, which done-when targets hold) and the figures (analysis/human_walking.py).
"""

import json
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis.human_walking import human_walking_figures, judge_human_walking
from drake_biped.analysis.records import load_log
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import load_task_gait

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "diagrams" / "human_walking.yaml")
    parser.add_argument("--output", type=Path, help="default: results/<scenario name>")
    parser.add_argument("--record", type=Path, help="a saved run folder (log.npz): no simulation")
    parser.add_argument("--visualize", choices=("meshcat", "none"), default="none")
    parser.add_argument("--window", type=float, nargs=2, default=(3.0, 5.0), help="figures [s]")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    gait = load_task_gait(scenario.task, scenario.model)
    if args.record is not None:
        folder = args.output or args.record
        log = load_log(args.record / "log.npz")
        run = json.loads((args.record / "summary.json").read_text())
    else:
        folder = args.output or ROOT / "results" / scenario.name
        meshcat = None
        if args.visualize == "meshcat":
            from pydrake.geometry import StartMeshcat

            meshcat = StartMeshcat()
        result = run_scenario(scenario, folder, args.visualize, meshcat)
        log, run = result.log, result.summary
    folder.mkdir(parents=True, exist_ok=True)
    record = judge_human_walking(log, gait, run, scenario.task.zmp_margin)
    human_walking_figures(log, record, folder, tuple(args.window))
    (folder / "human_walking.json").write_text(json.dumps(record.summary, indent=2))
    print(json.dumps(record.summary, indent=2))
    print(f"record and figures: {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
