"""Re-judges a saved run and redraws its figures from its record alone (no simulation).

python apps/redraw.py RUN_DIR [--scenario FILE] [--output DIR]

RUN_DIR holds log.npz (and summary.json); the scenario defaults to diagrams/<name>.yaml of the
summary's scenario name. Writes the figures to --output (default RUN_DIR) and prints the
metrics judged from the log.
"""

import json
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis import figures
from drake_biped.analysis.judge import judge, run_geometry
from drake_biped.analysis.records import load_log
from drake_biped.scenario import load_scenario


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=cli.run_folder, help="a run folder with log.npz")
    parser.add_argument("--scenario", type=Path, help="the scenario the run ran")
    parser.add_argument("--output", type=Path, help="where the figures go (default: the run)")
    args = parser.parse_args(argv)
    path = args.scenario
    if path is None:
        name = json.loads((args.run / "summary.json").read_text())["scenario"]
        path = Path(__file__).resolve().parent.parent / "diagrams" / f"{name}.yaml"
    scenario = load_scenario(path)
    log = load_log(args.run / "log.npz")
    geometry = run_geometry(scenario)
    found, kinematics = judge(log, geometry)
    output = args.output or args.run
    output.mkdir(parents=True, exist_ok=True)
    figures.save_all(scenario, log, output, geometry, kinematics)
    print(json.dumps(found, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
