"""Runs study scenarios and prints their comparison table (drake_biped.analysis.compare.run_study).

    python diagrams/studies/run_study.py SCENARIO.yaml ... [--output DIR] [--reuse] [--duration S]

The README says which scenarios each of its study numbers comes from.
"""

import argparse
import sys
from pathlib import Path

from drake_biped.analysis.compare import markdown_table, run_study


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=Path)
    parser.add_argument("--output", type=Path, default=Path("results/studies"))
    parser.add_argument("--reuse", action="store_true", help="tabulate saved runs only")
    parser.add_argument("--duration", type=float, help="override every scenario's duration [s]")
    args = parser.parse_args(argv)
    rows = run_study(args.scenarios, args.output, reuse=args.reuse, duration=args.duration)
    print(markdown_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
