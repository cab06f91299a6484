"""Every figure and table of the chapter by one command, next to the chapter's numbers.

    python apps/reproduce.py [--output results/reproduction] [--only NAME ...] [--quick]
        [--report-only] [--publish docs]

Runs the pieces in order (drake_biped/analysis/reproduction.py: table1, fig4, compare_zmp,
human_walking, push_compare, push_maps), each into OUTPUT/<piece>/, showing their progress and
wall times, and writes OUTPUT/reproduction.md (the chapter's claims beside ours, the agreement,
the figures). A failed piece is reported at the end and the others still run; the exit status is
then 1. --quick: short walks (a smoke run). --report-only: rewrite reproduction.md from the
outputs already there. --publish DIR: also write DIR/reproduction.md with its figures under
DIR/figures/ (a byte-identical file already there is linked, not copied).
"""

import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis import reproduction, reproduction_report

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=ROOT / "results" / "reproduction")
    parser.add_argument(
        "--only", action="append", choices=reproduction.PIECE_NAMES, help="run this piece only"
    )
    parser.add_argument("--quick", action="store_true", help="short walks: a smoke run")
    parser.add_argument("--report-only", action="store_true", help="no run: rewrite the report")
    parser.add_argument("--publish", type=Path, help="also write DIR/reproduction.md (docs)")
    args = parser.parse_args(argv)

    def echo(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    results = []
    if not args.report_only:
        results = reproduction.run_pieces(args.output, args.only, args.quick, echo)
    path = reproduction_report.write_report(args.output)
    echo(f"wrote {path}")
    if args.publish is not None:
        echo(f"wrote {reproduction_report.publish(args.output, args.publish)}")
    for r in results:
        echo(f"  {r.name:14s} {r.status:6s} {r.seconds:7.1f} s  {r.detail}")
    failed = [r.name for r in results if r.status != "ok"]
    if failed:
        echo(f"failed: {', '.join(failed)} (see {args.output}/<piece>/stderr.txt)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
