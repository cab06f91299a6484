"""The comparison table (drake_biped.analysis.compare) of saved run records, e.g. one scenario
run by two versions of the code (README "Timing": the lean tick's walks before and after).

    python diagrams/studies/compare_records.py RUN_DIR ... [--labels A B ...]
"""

import argparse
import sys
from pathlib import Path

from drake_biped.analysis.compare import comparison_row, load_run, markdown_table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run folders (log.npz, summary.json)")
    parser.add_argument("--labels", nargs="+", help="one label per run (default: the folders)")
    args = parser.parse_args(argv)
    labels = args.labels or [str(run) for run in args.runs]
    if len(labels) != len(args.runs):
        parser.error("give one label per run")
    runs = zip(args.runs, labels, strict=True)
    rows = [comparison_row(load_run(run, label)) for run, label in runs]
    print(markdown_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
