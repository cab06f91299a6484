"""Checks that two runs of one scenario walk alike (CI compares the demo on both Drakes).

python apps/compare_runs.py RUN_A RUN_B [--rtol 0.01]

RUN_A, RUN_B: run folders (or their summary.json), two ZMP walks or two human-inspired walks
(drake_biped.analysis.run_agreement says which figures each has). Prints the table; exits 1 if
they differ, 2 with a one-line error for records that cannot be compared.
"""

import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis.run_agreement import (
    DEFAULT_RTOL,
    agreement_table,
    compare_walks,
    load_walk,
)


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=2, type=Path, help="two run folders or summary.json files")
    parser.add_argument("--rtol", type=float, default=DEFAULT_RTOL, help="relative tolerance")
    args = parser.parse_args(argv)
    a, b = (load_walk(run) for run in args.runs)
    rows = compare_walks(a, b, args.rtol)
    print(agreement_table(rows, tuple(str(run) for run in args.runs)))
    if all(row.ok for row in rows):
        print(f"The runs agree (relative tolerance {args.rtol:g}).")
        return 0
    print(f"The runs differ (relative tolerance {args.rtol:g}).")
    return 1


if __name__ == "__main__":
    sys.exit(cli.run(main))
