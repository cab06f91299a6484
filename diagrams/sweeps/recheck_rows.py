"""Re-runs a random sample of a sweep's stored rows on the current code and compares them
field by field (all but wall_time): do rows made at another commit still hold?

    python diagrams/sweeps/recheck_rows.py --sweep diagrams/sweeps/default.yaml \
        --rows results/sweeps/default/rows.csv --controller zmp_separate --count 6 [--seed 1]

Prints one line per run: SAME, or the fields that differ (stored, now). Outcome fields
(survived, fall time and reason, steps, QP failures) decide whether a row still holds; the
peaks of a run that falls are chaotic and may differ in late digits.
"""

import argparse
import math
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from drake_biped.analysis.sweep import RunSpec, load_sweep, read_rows  # noqa: E402
from drake_biped.analysis.sweep_exec import _Runners  # noqa: E402

OUTCOME = ("survived", "fall_time", "fall_reason", "steps_after_push", "qp_failures", "error")


def _same(stored: str, now) -> bool:
    """A stored CSV cell against a fresh row's value (a CSV writes NaN as an empty cell)."""
    now = int(now) if isinstance(now, bool) else now
    if stored == str(now):
        return True
    try:
        a, b = float(stored or "nan"), float(now)
    except (TypeError, ValueError):
        return False
    return a == b or (math.isnan(a) and math.isnan(b))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", required=True)
    parser.add_argument("--rows", type=Path, required=True)
    parser.add_argument("--controller", required=True)
    parser.add_argument("--count", type=int, default=6)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    sweep = load_sweep(args.sweep)
    rows = [r for r in read_rows(args.rows) if r["controller"] == args.controller]
    if not rows:
        raise SystemExit(f"{args.rows}: no rows of controller {args.controller!r}")
    runners = _Runners(sweep, str(ROOT))
    outcomes_held = survival_held = 0
    sample = random.Random(args.seed).sample(rows, min(args.count, len(rows)))
    for stored in sample:
        spec = RunSpec(
            stored["controller"],
            stored["direction"],
            int(stored["step"]),
            float(stored["impulse"]),
            float(stored["duration"]),
            float(stored["phase"]),
        )
        now = runners.run(spec)
        diff = {
            k: (v, now[k])
            for k, v in stored.items()
            if k != "wall_time" and k in now and not _same(v, now[k])
        }
        outcomes_held += not any(k in diff for k in OUTCOME)
        survival_held += "survived" not in diff
        print(stored["key"], "SAME" if not diff else diff, flush=True)
    print(f"survived held in {survival_held} of {len(sample)} runs")
    print(f"every outcome field held in {outcomes_held} of {len(sample)} runs")


if __name__ == "__main__":
    main()
