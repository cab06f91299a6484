"""Push-robustness maps: runs a sweep file's pushed walks (on Ray) and draws their maps.

    python apps/push_map.py --sweep diagrams/sweeps/small.yaml [--workers N] [--address ADDR]
        [--results FILE] [--no-ray] [--maps-only]

Rows go to results/sweeps/<sweep name>/rows.csv as they arrive; run it again to resume (rows
already there are skipped). The maps and the summary table land beside the rows.
"""

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drake_biped import cli  # noqa: E402
from drake_biped.analysis.sweep import load_sweep, read_rows  # noqa: E402
from drake_biped.analysis.sweep_exec import run_sweep  # noqa: E402
from drake_biped.analysis.sweep_maps import save_maps  # noqa: E402


def main() -> None:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", required=True, help="a sweep file (diagrams/sweeps/*.yaml)")
    parser.add_argument("--address", help="a Ray cluster to join (default: start one locally)")
    parser.add_argument("--workers", type=int, help="Ray actors (default: one per CPU)")
    parser.add_argument("--results", type=Path, help="the rows file (default under results/)")
    parser.add_argument("--no-ray", action="store_true", help="a plain loop in this process")
    parser.add_argument("--maps-only", action="store_true", help="draw the maps of the rows")
    parser.add_argument("--limit", type=int, help="run at most this many of the pending runs")
    args = parser.parse_args()

    sweep = load_sweep(args.sweep)
    results = args.results or ROOT / "results" / "sweeps" / sweep.name / "rows.csv"
    if not args.maps_only:
        stats = run_sweep(
            sweep,
            results,
            ROOT,
            workers=args.workers,
            address=args.address,
            use_ray=not args.no_ray,
            limit=args.limit,
        )
        print(json.dumps(stats))
    table = save_maps(sweep, read_rows(results), results.parent)
    print(table)
    print(f"rows: {results}\nmaps: {results.parent}")


if __name__ == "__main__":
    sys.exit(cli.run(main))
