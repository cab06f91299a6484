"""The loop's systems in several versions, A/B/... in one process: each round simulates the
scenario's first seconds once per variant (its order rotated round by round), every variant
with the same controller; prints the medians over rounds of the CPU time per plant step, the
tick's share, the rest of the loop and its pieces (drake_biped/bench/loop.loop_breakdown).

A variant is a folder holding com_sensor.py, foot_wrench_sensor.py, lipm_mpc_planner.py and
push_injector.py (bench.loop.systems_from; e.g. `git archive HEAD drake_biped/systems | tar -x
-C /tmp/v0`: /tmp/v0/drake_biped/systems), or `.` for today's package; every variant's record
computes the COM after the run (no COM logger in the loop).

    python diagrams/studies/loop_variants.py DIR_A DIR_B ... [--rounds 4]
        [--scenario studies/zmp_walking_daqp] [--seconds 3]
"""

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

import numpy as np

from drake_biped.bench.loop import loop_breakdown, systems_from
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
KEYS = ("per_step_us", "tick_per_step_us", "rest_of_loop_us")


def variant_systems(folder: str):
    """A context manager building the loop's systems of `folder` (`.`: today's) and the
    callbacks loop_breakdown times."""
    if folder == ".":
        return contextlib.nullcontext(None)
    path = Path(folder).resolve()
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    return systems_from(path.name)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="+")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--scenario", default="studies/zmp_walking_daqp")
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args(argv)
    if len({Path(v).resolve().name for v in args.variants}) != len(args.variants):
        raise SystemExit("each variant folder needs its own name (they are imported by it)")
    scenario = load_scenario(ROOT / "diagrams" / f"{args.scenario}.yaml")
    rows: dict[str, list[dict]] = {v: [] for v in args.variants}
    loads = []
    for k in range(args.rounds):
        shift = k % len(args.variants)
        for variant in args.variants[shift:] + args.variants[:shift]:
            loads.append(os.getloadavg()[0])
            with variant_systems(variant) as callbacks:
                extra = {} if callbacks is None else {"callbacks": callbacks}
                row = loop_breakdown(scenario, args.seconds, bare=False, **extra)
            rows[variant].append(row)
            print(f"round {k} {variant}: {json.dumps(row)}", file=sys.stderr)
    pieces = sorted({key for runs in rows.values() for r in runs for key in r if "us/step" in key})
    header = ["variant", "CPU", "tick", "rest of loop", *pieces, "unattributed", "real-time factor"]
    print(
        f"{args.scenario}, {args.seconds:g} s, {args.rounds} rounds, 1-minute load average "
        f"{min(loads):.1f} to {max(loads):.1f}; medians over rounds [CPU us per plant step]\n"
    )
    print("| " + " | ".join(header) + " |\n|" + "---|" * len(header))
    for variant, runs in rows.items():

        def med(key, runs=runs):
            values = [r[key] for r in runs if key in r]
            return float(np.median(values)) if values else float("nan")

        cells = [f"{med(key):.0f}" for key in (*KEYS, *pieces, "unattributed_us")]
        cells.append(f"{med('real_time_factor'):.2f}")
        print("| " + " | ".join([variant, *cells]).replace("nan", "-") + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
