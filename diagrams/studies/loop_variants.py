"""The loop's systems in several versions, A/B/... in one process: each round simulates the
scenario's first seconds once per variant (its order rotated round by round), every variant
with the same controller; prints the medians over rounds of the CPU time per plant step, the
tick's share, the rest of the loop and its pieces (drake_biped/bench/loop.loop_breakdown).

A variant is a folder holding com_sensor.py, foot_wrench_sensor.py, lipm_mpc_planner.py and
push_injector.py (bench.loop.systems_from; e.g. `git archive HEAD drake_biped/systems
drake_biped/run.py | tar -x -C /tmp/v0`: /tmp/v0/drake_biped/systems), optionally followed by
`,RUN_PY`, a run.py whose RunMonitor the variant's run uses (/tmp/v0/drake_biped/run.py), or
`.` for today's package; every variant's record computes the COM after the run (no COM
logger in the loop).

    python diagrams/studies/loop_variants.py DIR_A[,RUN_PY_A] DIR_B ... [--rounds 4]
        [--scenario studies/zmp_walking_daqp] [--seconds 3] [--signals state diagnostics ...]

--signals: the scenario's logging.signals (default: its own; a sweep logs state, diagnostics
and centroidal_momentum). A variant folder that also holds a diagram.py (another version's
drake_biped/diagram.py copied beside its systems) brings its controller too
(bench.loop.systems_from). --same-bits first runs each variant once and checks that every
logged array (the diagnostics less their wall-clock entries) equals the first variant's to
the bit.
"""

import argparse
import contextlib
import dataclasses
import importlib.util
import json
import os
import sys
from pathlib import Path

import numpy as np

from drake_biped.bench.loop import closed_loop_run, loop_breakdown, systems_from
from drake_biped.scenario import LoggingConfig, load_scenario

ROOT = Path(__file__).resolve().parents[2]
KEYS = ("per_step_us", "tick_per_step_us", "rest_of_loop_us")


@contextlib.contextmanager
def variant_systems(variant: str):
    """While active, the loop is built with the systems (and the run monitor) of `variant`
    (`.`: today's); yields the callbacks loop_breakdown times (None: today's)."""
    if variant == ".":
        yield None
        return
    folder, _, run_file = variant.partition(",")
    path = Path(folder).resolve()
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    import drake_biped.run as run

    monitor = run.RunMonitor
    if run_file:
        name = f"{path.name}_run"
        spec = importlib.util.spec_from_file_location(name, run_file)
        module = sys.modules[name] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        run.RunMonitor = module.RunMonitor  # (loop_breakdown builds run.RunMonitor)
    try:
        with systems_from(path.name) as callbacks:
            yield callbacks
    finally:
        run.RunMonitor = monitor


def logged_arrays(scenario, seconds: float) -> dict[str, np.ndarray]:
    """The scenario's first `seconds`, simulated: its record's arrays (the diagnostics less
    their wall-clock entries), as build_diagram builds it now."""
    from drake_biped.control.controller_io import DIAGNOSTICS

    log = closed_loop_run(scenario, seconds)[2]
    keep = [i for i, name in enumerate(DIAGNOSTICS) if name not in ("qp_solve_time", "tick_time")]
    arrays = {"t": log.t, "q": log.q, "v": log.v, "u": log.u, "foot_wrench": log.foot_wrench}
    arrays["other_contacts"] = log.other_contacts
    return arrays | {"diagnostics": log.diagnostics[:, keep]} | log.extra


def same_bits(scenario, seconds: float, variants: list[str]) -> list[str]:
    """The variants whose logged arrays differ from the first variant's (by name and array)."""
    first, differ = None, []
    for variant in variants:
        with variant_systems(variant):
            arrays = logged_arrays(scenario, seconds)
        if first is None:
            first = arrays
            continue
        for name in first.keys() | arrays.keys():
            a, b = first.get(name), arrays.get(name)
            if a is None or b is None or a.shape != b.shape or not np.array_equal(a, b, True):
                differ.append(f"{variant}: {name}")
    return differ


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="+")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--scenario", default="studies/zmp_walking_daqp")
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--signals", nargs="+", help="the logged signals (logging.signals)")
    parser.add_argument("--same-bits", action="store_true", help="check the logs first")
    args = parser.parse_args(argv)
    if len({Path(v.partition(",")[0]).resolve().name for v in args.variants}) != len(args.variants):
        raise SystemExit("each variant folder needs its own name (they are imported by it)")
    scenario = load_scenario(ROOT / "diagrams" / f"{args.scenario}.yaml")
    if args.signals:
        logging = LoggingConfig(args.signals, scenario.logging.period)
        scenario = dataclasses.replace(scenario, logging=logging)
    if args.same_bits:
        differ = same_bits(scenario, args.seconds, args.variants)
        print("logged arrays: " + ("; ".join(differ) if differ else "the same bits"), flush=True)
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
    signals = f"signals {' '.join(args.signals)}, " if args.signals else ""
    print(
        f"{args.scenario}, {signals}{args.seconds:g} s, {args.rounds} rounds, 1-minute load "
        f"average {min(loads):.1f} to {max(loads):.1f}; medians over rounds "
        "[CPU us per plant step]\n"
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
