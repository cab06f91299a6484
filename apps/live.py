"""Walk live in the browser: a scenario's walk in real time in Meshcat, with push buttons,
force and duration sliders, pause, reset and a controller choice (drake_biped/live/).

    python apps/live.py --scenario diagrams/zmp_walking.yaml

Open the printed Meshcat URL; Ctrl-C stops and saves the run's record (results/live_<name>/).
"""

import sys
from pathlib import Path

from pydrake.geometry import StartMeshcat

from drake_biped import cli
from drake_biped.live.session import LiveOptions, run_live
from drake_biped.scenario import load_scenario


def main() -> None:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", required=True, help="a walking (or standing) scenario")
    parser.add_argument("--output", type=Path, help="record folder (default results/live_NAME)")
    parser.add_argument("--duration", type=float, help="stop after this simulated time [s]")
    parser.add_argument("--realtime-rate", type=float, default=1.0, help="target rate")
    parser.add_argument("--force", type=float, help="push force [N] (default: 700 N by mass)")
    parser.add_argument("--push-duration", type=float, help="push duration [s] (default 0.05)")
    parser.add_argument(
        "--start-paused", action="store_true", help='start on a click of "Pause / resume"'
    )
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    options = LiveOptions(
        output_dir=args.output or Path("results") / f"live_{scenario.name}",
        duration=args.duration,
        realtime_rate=args.realtime_rate,
        start_paused=args.start_paused,
        force=args.force,
        push_duration=args.push_duration,
    )
    for folder in run_live(scenario, StartMeshcat(), options):
        print(f"live: record in {folder}")


if __name__ == "__main__":
    sys.exit(cli.run(main))
