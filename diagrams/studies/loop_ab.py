"""The loop around the controller tick before and after it was made cheaper (issue 12), A/B in
one process: each round simulates every scenario's first seconds with the loop's systems of
another version (`--before`: by default frozen at commit 125c078, tests/loop_before/; their COM
logged in the loop, as before the record computed it from the state log) and with today's (the
same controller, the same trajectory to the bit: tests/test_loop_identity.py), alternating
which goes first, then today's without loggers and without the run monitor (what they cost);
today's row also times the record's COM computed after the run. Prints, per scenario and
variant, the medians over rounds of the CPU time per plant step (this process's: the wall clock
of a shared machine also counts the other jobs' turns), the tick's share, the rest of the loop
and its pieces (drake_biped/bench/loop.py), the bare plant's step [us], and the real-time
factor (wall clock).

    python diagrams/studies/loop_ab.py [--rounds 2] [--scenarios studies/zmp_walking_daqp:5 ...]
    python diagrams/studies/loop_ab.py --tight   # the pieces alone, on fixed inputs
    python diagrams/studies/loop_ab.py --before DIR   # DIR: another version's systems, e.g.
        # git archive 957d27b drake_biped/systems | tar -x -C /tmp/r2 (the session's start);
        # DIR = /tmp/r2/drake_biped/systems

--tight: the pieces called alone, the two versions interleaved batch by batch, in a pushed
ZMP walk at t = 1.2 s (a 60 N push from 1.0 s for 0.5 s, so the push injector's output is
live), medians of CPU us per call (drake_biped/bench/loop.tight_ab).
"""

import argparse
import contextlib
import dataclasses
import json
import os
import sys
from pathlib import Path

import numpy as np

from drake_biped.bench.loop import com_logged_in_loop, loop_breakdown, systems_from, tight_ab
from drake_biped.scenario import AtTime, PushConfig, load_scenario

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ("studies/zmp_walking_daqp:5", "zmp_walking:3", "unified_qp:3", "nominal_clf_qp:3")
VARIANTS = ("before", "after", "after, no loggers", "after, no monitor")


def measure(scenario, duration: float, variant: str, before: str = "loop_before") -> dict:
    if variant == "before":
        with com_logged_in_loop(), systems_from(before) as callbacks:
            return loop_breakdown(scenario, duration, bare=False, callbacks=callbacks)
    return loop_breakdown(
        scenario,
        duration,
        loggers="none" if "no loggers" in variant else "all",
        monitor="no monitor" not in variant,
        bare=variant == "after",
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--scenarios", nargs="+", default=DEFAULT, help="STEM:SECONDS ...")
    parser.add_argument("--output", type=Path, default=Path("results/loop_ab.json"))
    parser.add_argument("--tight", action="store_true", help="the pieces alone, A/B")
    parser.add_argument(
        "--before",
        type=Path,
        default=ROOT / "tests" / "loop_before",
        help="a folder with the 'before' version's com_sensor.py, foot_wrench_sensor.py, "
        "lipm_mpc_planner.py and push_injector.py",
    )
    args = parser.parse_args(argv)
    sys.path.insert(0, str(args.before.resolve().parent))  # the 'before' systems' package
    before = args.before.resolve().name
    if args.tight:
        scenario = load_scenario(ROOT / "diagrams" / "studies" / "zmp_walking_daqp.yaml")
        scenario = dataclasses.replace(scenario, push=PushConfig(60.0, AtTime(1.0), 0.5))
        variants = {"before": lambda: systems_from(before), "after": contextlib.nullcontext}
        load = os.getloadavg()[0]
        result = tight_ab(scenario, 1.2, variants)
        print(f"1-minute load average {load:.1f}; median CPU us per call\n")
        print("| piece | before | after |\n|---|---|---|")
        for piece in result["after"]:
            print(f"| {piece} | {result['before'][piece]:.1f} | {result['after'][piece]:.1f} |")
        return 0
    runs = [(stem, float(seconds)) for stem, seconds in (s.split(":") for s in args.scenarios)]
    rows: dict[tuple[str, str], list[dict]] = {}
    loads = []
    for k in range(args.rounds):
        for stem, seconds in runs:
            scenario = load_scenario(ROOT / "diagrams" / f"{stem}.yaml")
            order = VARIANTS if k % 2 == 0 else (VARIANTS[1], VARIANTS[0], *VARIANTS[2:])
            for variant in order:
                loads.append(os.getloadavg()[0])
                row = measure(scenario, seconds, variant, before)
                rows.setdefault((stem, variant), []).append(row)
                print(f"round {k} {stem} {variant}: {json.dumps(row)}", file=sys.stderr)
    print(
        f"{args.rounds} rounds, 1-minute load average {min(loads):.1f} to {max(loads):.1f}; "
        "medians over rounds [CPU us per 1 ms plant step]\n"
    )
    pieces = sorted(
        {key for runs_ in rows.values() for r in runs_ for key in r if "us/step" in key}
    )
    header = ["scenario (s)", "variant", "CPU", "tick", "rest of loop", *pieces,
              "unattributed", "bare plant step", "real-time factor"]  # fmt: skip
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    summary = {}
    for (stem, variant), runs_ in rows.items():

        def med(key, runs_=runs_):
            values = [r[key] for r in runs_ if key in r]
            return float(np.median(values)) if values else float("nan")

        seconds = dict(runs)[stem]
        keys = ("per_step_us", "tick_per_step_us", "rest_of_loop_us",
                *pieces, "unattributed_us", "bare_plant_step_us")  # fmt: skip
        cells = [f"{stem} ({seconds:g})", variant, *(f"{med(k):.0f}" for k in keys)]
        cells.append(f"{med('real_time_factor'):.2f}")
        print("| " + " | ".join(c.replace("nan", "-") for c in cells) + " |")
        summary[f"{stem} / {variant}"] = runs_
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"loads": loads, "runs": summary}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
