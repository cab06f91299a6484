"""Clarabel's CLF-QP tick (MathematicalProgram) of two variants, A/B in one closed loop, tick by
tick: another commit's `ParametricQp` (control/qp.py; or a file's) against today's, or today's
under other Clarabel options.

    python diagrams/studies/clarabel_tick_ab.py OLD [--rounds 3] [--seconds 3]
        [--scenarios zmp_walking stand]
    python diagrams/studies/clarabel_tick_ab.py --options '{"presolve_enable": 0}' [...]

The controller's CLF-QP (Clarabel) holds one program of each variant per contact mode and
updates and solves the one of the tick's variant: OLD's control/qp.py (a commit's, `git show`,
or a file's; imported beside today's) or today's with `--options` over the project's. The
variants take turns tick by tick (which one takes the even ticks alternates by round), so both
see the same states and the same moments of the machine's load, each tick after the other's.
Variants that solve to the same bits walk the shipped walk; others walk a mix (timing only:
judge their solutions with mp_solver_settings.py and apps/simulate.py). Update and solve are
timed around the variant's calls, alike for both; the tick and its other pieces by
bench/tick.TickProfiler. Prints per scenario the medians over rounds of each variant's tick
median and 10th percentile and of its pieces [us] ("old" the other variant, "new" today's),
with the 1-minute load average. --check: every tick's QP solved by the other variant too (off
the clock, but it warms the caches: no timing), and the share solved to the same bits.
"""

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from drake_biped.bench.commit_code import import_source, source_at
from drake_biped.bench.tick import ab_markdown, add_round, profiled, tick_stats, with_solver
from drake_biped.control import clf_qp, qp
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController

ROOT = Path(__file__).resolve().parents[2]


class Variants:
    """The CLF-QP's programs of both variants, the tick's chosen by `use` (index 0 or 1)."""

    def __init__(self, makers):
        self.makers, self.current, self.profiler = makers, 0, None
        self.checked = self.same = 0
        self.check = False

    def factory(self, *args, **kwargs):
        """clf_qp.ParametricQp's stand-in: one program of each variant (Clarabel only)."""
        if args[3] != "clarabel":
            raise ValueError("clarabel_tick_ab: the scenario's CLF-QP must use Clarabel")
        return _Alternating(self, [make(*args, **kwargs) for make in self.makers])


class _Alternating:
    """One contact mode's programs; update and solve go to the tick's variant, timed here."""

    def __init__(self, variants: Variants, programs):
        self._variants, self._programs = variants, programs
        self._args = None
        # The methods themselves, under TickProfiler's wrappers of ParametricQp's (today's):
        # both variants' calls timed alike, here.
        self._methods = [
            [getattr(m, "__wrapped__", m) for m in (type(p).update, type(p).solve)]
            for p in programs
        ]

    def __getattr__(self, name):  # num_ineq, num_fallbacks, ...: the first variant's
        return getattr(self._programs[0], name)

    def update(self, *args):
        v = self._variants
        self._args = args
        start = time.perf_counter()
        self._methods[v.current][0](self._programs[v.current], *args)
        if v.profiler._current is not None:  # inside a tick
            v.profiler._current["update"] = time.perf_counter() - start

    def solve(self, initial_guess=None):
        v = self._variants
        start = time.perf_counter()
        result = self._methods[v.current][1](self._programs[v.current], initial_guess)
        if v.profiler._current is not None:
            v.profiler._current["solve"] = time.perf_counter() - start
        if v.check:  # off the clock: the other variant on the same QP
            other = self._programs[1 - v.current]
            other.update(*self._args)
            v.checked += 1
            v.same += bool(np.array_equal(other.solve(initial_guess).x, result.x))
        return result


def makers(old: str | None, options: dict, folder: Path):
    """The two variants' ParametricQp makers: (today's, OLD's: a commit or a qp.py file) or
    (today's, today's with `options` over the CLF-QP's)."""
    if old is not None:
        path = Path(old)
        text = path.read_text() if path.is_file() else source_at(old, "drake_biped/control/qp.py")
        return qp.ParametricQp, import_source(text, "clarabel_ab_old_qp", folder).ParametricQp

    def with_options(*args, solver_options=None, **kwargs):
        merged = {**(solver_options or {}), **options}
        return qp.ParametricQp(*args, solver_options=merged, **kwargs)

    return qp.ParametricQp, with_options


def run(variants: Variants, stem: str, seconds: float, first: int) -> dict:
    """One closed loop, the variants alternating tick by tick, `first` on the even ticks: per
    variant ("old" the second, "new" today's) its ticks' `tick_stats`."""
    scenario = with_solver(load_scenario(ROOT / "diagrams" / f"{stem}.yaml"), "clarabel")
    tick, flags = QpController._tick, []

    def alternating(controller, context, discrete_state):
        variants.current = first if len(flags) % 2 == 0 else 1 - first
        flags.append(variants.current)
        return tick(controller, context, discrete_state)

    patches = ((clf_qp, "ParametricQp", variants.factory), (QpController, "_tick", alternating))
    with profiled(*patches) as profiler:
        variants.profiler = profiler
        simulate(dataclasses.replace(scenario, duration=seconds), progress=False)
    rows = list(zip(flags, profiler.ticks, strict=True))[2:]  # past the initialization's
    return {
        version: tick_stats([r for f, r in rows if f == index])
        for version, index in (("new", 0), ("old", 1))
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", nargs="?", help="the other control/qp.py: a commit or a file")
    parser.add_argument("--options", default="{}", help="JSON: Clarabel options (no OLD)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--scenarios", nargs="+", default=["zmp_walking", "stand"])
    parser.add_argument("--check", action="store_true", help="compare the variants' solutions")
    args = parser.parse_args(argv)
    options = {k: qp.option_value(v) for k, v in json.loads(args.options).items()}
    if (args.old is None) == (not options):
        parser.error("give OLD or --options, not both")
    with tempfile.TemporaryDirectory() as folder:
        variants = Variants(makers(args.old, options, Path(folder)))
        variants.check = args.check
        results, loads = {s: {"old": [], "new": []} for s in args.scenarios}, []
        for k in range(args.rounds):
            for stem in args.scenarios:
                loads.append(os.getloadavg()[0])
                row = run(variants, stem, args.seconds, first=k % 2)
                add_round(results, k, stem, row)
    other = f"{args.old}'s qp.py" if args.old else f"options {options}"
    print(
        f"\n1-minute load average {min(loads):.1f} to {max(loads):.1f}; Clarabel; old ({other})"
        f" / new (today's) [us], the median over {args.rounds} rounds of each variant's median"
        " (and 10th percentile)"
    )
    if args.check:  # the other variant's solves warmed the caches: no timing
        print(f"same bits on {variants.same} of {variants.checked} QPs")
        return 0
    print()
    print(ab_markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
