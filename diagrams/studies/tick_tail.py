"""What makes the controller tick's tail (issue 12: p99 at most 2.5x the median tick): the
closed loop's slow ticks, each with what happened in and around it, and the garbage collector's
settings A/B.

    python diagrams/studies/tick_tail.py [--scenarios studies/zmp_walking_daqp ...]
        [--seconds 3] [--rounds 3] [--variants default "gc frozen" ...]

Each run is the bench's closed loop (bench/tick.closed_loop's: run.simulate, figures off, under
bench/tick.TickProfiler) with a `TailRecorder` around every tick: its wall time, this thread's
CPU time and involuntary context switches during it (the kernel gave the core to another
process) and since the tick before (another process ran on the core between the two ticks),
its minor page faults (fresh memory touched), the garbage collections that overlapped it
(gc.callbacks), a planner re-plan since the tick before (the separate LIPM-MPC's update, in the
same plant step), the controller's contact mode and QP iterations after it, a fallback solve.
`attribute` flags the slow ticks (above FACTOR x the median; the 1 % slowest, as the bench's
p99 counts them; the 1 % slowest of the ticks that kept their core) by each cause and gives
each its first cause in CAUSES' order.

Variants (VARIANTS), interleaved round by round in one process: Python's collector as it is,
frozen after the diagram's build (gc.freeze: the build's objects leave the collections), with a
gen-0 threshold ten times the default, and off for the run.

Measured (2026-12-21; this study at 14da057 to 02caa71, the tick before 7a5c685's compiled core;
the machine shared with the other engineers' jobs at load 3.5 to 8.6 on its 2 cores; the ZMP
walk and the CLF-K-QP with DAQP, 3 s runs x 4 variants x 3 rounds and 10 s runs x 2 variants x 3
rounds): p99 / median 6.2 to 29.7 (2.50 and 2.69 in the two runs that lost their core least);
1901 of the 1920 ticks at or above a run's p99 lost their core during the tick (an involuntary
context switch). The ticks that kept it: p99 1.3 to 2.6x the median; of their 1 % slowest (10 s
runs), 823 of 943 had lost the core between the tick before and this one (caches cold: the
evaluation 170-250 us and the assembly 105-150 us over their medians). Python's collector: about
3 gen-0 collections a second (60-115 us), 2 gen-1 in 10 s (0.23-1.26 ms; 0.10-0.17 ms frozen),
no gen-2; inside a tick at or above the p99: 3 of the 1920. Mode switches, re-plans, DAQP
iterations, fallbacks: 11, 13, 0 and 0 of them. Frozen, with a larger gen-0 threshold or off,
the collector moved no ratio beyond the runs' spread. Run at nice 0 (the other jobs at nice 10,
load 3.2; 10 s ZMP walk, the compiled core of 7a5c685): 2.5 % of the ticks lost their core and
made 90 of the 100 slowest; p99 2.95x, 2.28x for the ticks that kept their core.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import gc
import json
import os
import resource
import time
from pathlib import Path

import numpy as np

from drake_biped.bench.tick import PIECES, TickProfiler
from drake_biped.control.controller_io import DIAG
from drake_biped.control.qp import ParametricQp
from drake_biped.scenario import load_scenario
from drake_biped.systems.lipm_mpc_planner import LipmMpcPlanner
from drake_biped.systems.qp_controller import QpController

# getrusage per thread is Linux's; elsewhere the process's counts (one thread ticks here)
_RUSAGE_THREAD = getattr(resource, "RUSAGE_THREAD", resource.RUSAGE_SELF)

ROOT = Path(__file__).resolve().parents[2]
FACTOR = 2.5  # issue 12: p99 at most 2.5x the median
AFTER_SWITCH = 3  # ticks counted as "after a mode switch" (the switch's tick included)
# A tick's causes, in the order its first cause is picked: off the core first (the wall time
# then is not the tick's work), then what the process did.
CAUSES = ("preempted", "off CPU", "switched before", "gc", "fallback", "mode switch", "re-plan",
          "page faults", "iterations")  # fmt: skip
FIELDS = ("t", "start", "wall", "cpu", "switches", "switches_before", "faults", "mode",
          "iterations", "fallback")  # fmt: skip


class TailRecorder:
    """Per-tick records (FIELDS) of the controller's ticks, the garbage collections and the
    planner's re-plans, while active (a context manager; perf_counter times [s])."""

    def __init__(self):
        self.rows: list[tuple] = []
        self.pieces: list[dict] = []  # TickProfiler's pieces of each tick
        self.collections: list[tuple[float, float, int]] = []  # (start, stop, generation)
        self.replans: list[float] = []  # start times
        self._gc_start = 0.0
        self._fallback = False
        self._switches = resource.getrusage(_RUSAGE_THREAD).ru_nivcsw  # at the last tick
        self._stack = contextlib.ExitStack()

    def _on_gc(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._gc_start = time.perf_counter()
        else:
            self.collections.append((self._gc_start, time.perf_counter(), info["generation"]))

    def _patch(self, cls, name: str, make):
        method = cls.__dict__[name]
        setattr(cls, name, functools.wraps(method)(make(method)))
        self._stack.callback(setattr, cls, name, method)

    def __enter__(self):
        profiler = self._stack.enter_context(TickProfiler())
        thread = _RUSAGE_THREAD

        def tick(method):
            def wrapper(controller, context, discrete_state):
                self._fallback = False
                before = resource.getrusage(thread)
                cpu = time.thread_time()
                start = time.perf_counter()
                try:
                    return method(controller, context, discrete_state)
                finally:
                    wall = time.perf_counter() - start
                    cpu = time.thread_time() - cpu
                    after = resource.getrusage(thread)
                    diag = discrete_state.get_value(0)[controller.block("diagnostics")]
                    self.rows.append((
                        context.get_time(), start, wall, cpu,
                        after.ru_nivcsw - before.ru_nivcsw, before.ru_nivcsw - self._switches,
                        after.ru_minflt - before.ru_minflt,
                        diag[DIAG["mode"]], diag[DIAG["qp_iterations"]], self._fallback,
                    ))  # fmt: skip
                    self.pieces.append(profiler.ticks[-1])
                    self._switches = after.ru_nivcsw

            return wrapper

        def fallback(method):
            def wrapper(*args, **kwargs):
                self._fallback = True
                return method(*args, **kwargs)

            return wrapper

        def replan(method):
            def wrapper(*args, **kwargs):
                self.replans.append(time.perf_counter())
                return method(*args, **kwargs)

            return wrapper

        self._patch(QpController, "_tick", tick)  # outside TickProfiler's own wrapper
        self._patch(ParametricQp, "_solve_fallback", fallback)
        self._patch(LipmMpcPlanner, "_replan", replan)
        gc.callbacks.append(self._on_gc)
        self._stack.callback(gc.callbacks.remove, self._on_gc)
        return self

    def __exit__(self, *exc):
        self._stack.close()

    def arrays(self) -> dict[str, np.ndarray]:
        ticks = dict(zip(FIELDS, map(np.asarray, zip(*self.rows, strict=True)), strict=True))
        for piece in (*PIECES, "tick"):
            ticks[piece] = np.array([p[piece] for p in self.pieces])
        return ticks


def _in_collection(start, end, collections: np.ndarray) -> np.ndarray:
    """Per tick [start, end): the generation of a collection overlapping it, else -1."""
    if not len(collections):
        return np.full(len(start), -1)
    order = np.argsort(collections[:, 0])
    c_start, c_stop, generation = collections[order].T
    k = np.searchsorted(c_stop, start, side="right")  # the first collection ending after start
    hit = (k < len(c_stop)) & (c_start[np.minimum(k, len(c_stop) - 1)] < end)
    return np.where(hit, generation[np.minimum(k, len(c_stop) - 1)], -1).astype(int)


def cause_flags(ticks: dict, collections: np.ndarray, replans: np.ndarray) -> dict:
    """{cause: a bool per tick} (CAUSES), and "gc generation" (-1: none)."""
    wall, start = ticks["wall"], ticks["start"]
    end = start + wall
    mode = ticks["mode"]
    switch = np.r_[False, mode[1:] != mode[:-1]]
    last_switch = np.maximum.accumulate(np.where(switch, np.arange(len(mode)), -len(mode)))
    replans = np.sort(np.asarray(replans, dtype=float))
    previous_end = np.r_[-np.inf, end[:-1]]
    replanned = np.searchsorted(replans, end) > np.searchsorted(replans, previous_end)
    iterations = ticks["iterations"]
    generation = _in_collection(start, end, np.asarray(collections, dtype=float).reshape(-1, 3))
    return {
        "preempted": ticks["switches"] > 0,  # the kernel ran another process meanwhile
        # the wall clock well past the thread's CPU time, with no switch counted (interrupts,
        # the hypervisor)
        "off CPU": (ticks["switches"] == 0) & (wall - ticks["cpu"] > 0.5 * np.median(wall)),
        # ... or between the tick before and this one: another process ran on the core (and
        # left the caches cold)
        "switched before": ticks["switches_before"] > 0,
        "gc": generation >= 0,
        "fallback": ticks["fallback"].astype(bool),
        "mode switch": np.arange(len(mode)) - last_switch < AFTER_SWITCH,
        "re-plan": replanned,
        "page faults": ticks["faults"] > 0,
        "iterations": iterations > max(2 * np.median(iterations), np.median(iterations) + 2),
        "gc generation": generation,
    }


def attribute(ticks: dict, collections, replans, skip: int = 1, factor: float = FACTOR) -> dict:
    """The ticks' tail (the first `skip` left out, as TickProfiler.summary does): median and
    p99 of the wall and CPU times [us], and for the slow ticks (wall above `factor` x the
    median), the 1 % slowest (at or above the p99) and the 1 % slowest of the ticks that kept
    their core (not preempted): their count, how many have each cause,
    how many have it as their first cause (CAUSES' order; "none" when no cause), the
    collections' generations among them, and each piece's median excess over the median tick."""
    flags = cause_flags(ticks, collections, replans)
    keep = slice(skip, None)
    wall, cpu = ticks["wall"][keep], ticks["cpu"][keep]
    flags = {cause: f[keep] for cause, f in flags.items()}
    median, p99 = np.median(wall), np.percentile(wall, 99)
    kept = ~flags["preempted"]
    kept_p99 = np.percentile(wall[kept], 99) if kept.any() else np.nan
    out = {
        "ticks": len(wall),
        "wall_median_us": 1e6 * median,
        "wall_p99_us": 1e6 * p99,
        "wall_p99_ratio": p99 / median,
        "cpu_median_us": 1e6 * np.median(cpu),
        "cpu_p99_ratio": np.percentile(cpu, 99) / np.median(cpu),
        "preempted": int((~kept).sum()),
        # the tail of the ticks that kept their core: what an idle machine would leave
        "kept_core_p99_ratio": kept_p99 / median,
    }
    # {contact mode (controller_io.MODES' code): (ticks, median and p99 of those that kept
    # their core [us])}: a mode that costs more makes a tail of its own
    modes, out["modes"] = ticks["mode"][keep], {}
    for mode in np.unique(modes):
        w = wall[kept & (modes == mode)]
        if len(w):
            out["modes"][int(mode)] = (
                int(np.sum(modes == mode)), 1e6 * np.median(w), 1e6 * np.percentile(w, 99)
            )  # fmt: skip
    first = np.full(len(wall), "none", dtype=object)
    for cause in reversed(CAUSES):
        first[flags[cause]] = cause
    groups = (
        ("slow", wall > factor * median),
        ("top1", wall >= p99),
        ("kept_top1", kept & (wall >= kept_p99)),
    )
    for name, sel in groups:
        group = {"count": int(sel.sum())}
        group["with"] = {c: int((flags[c] & sel).sum()) for c in CAUSES}
        group["first"] = {c: int((first[sel] == c).sum()) for c in (*CAUSES, "none")}
        generations = flags["gc generation"][sel]
        group["gc_generations"] = {int(g): int((generations == g).sum()) for g in (0, 1, 2)}
        group["excess_us"] = {
            piece: 1e6 * float(np.median(ticks[piece][keep][sel]) - np.median(ticks[piece][keep]))
            if sel.any()
            else 0.0
            for piece in (*PIECES, "tick")
        }
        out[name] = group
    return out


@contextlib.contextmanager
def gc_variant(name: str):
    """The collector as VARIANTS[name] sets it, for the length of the block."""
    from drake_biped import run

    build = run.build_diagram
    threshold = gc.get_threshold()
    gc.collect()
    if name == "gc frozen":

        def frozen_build(*args, **kwargs):
            built = build(*args, **kwargs)
            gc.collect()
            gc.freeze()  # the build's (and everything before's) objects leave the collections
            return built

        run.build_diagram = frozen_build
    elif name == "gen-0 threshold x10":
        gc.set_threshold(10 * threshold[0], *threshold[1:])
    elif name == "gc off":
        gc.disable()
    try:
        yield
    finally:
        run.build_diagram = build
        gc.set_threshold(*threshold)
        gc.enable()
        gc.unfreeze()


VARIANTS = ("default", "gc frozen", "gen-0 threshold x10", "gc off")


def tail_run(scenario, seconds: float, variant: str = "default") -> dict:
    """One closed loop of `seconds` under `variant`: attribute's dict, with the collections'
    count by generation over the whole run, the re-plans' and the real-time factor."""
    from drake_biped.run import simulate

    scenario = dataclasses.replace(scenario, duration=min(seconds, scenario.duration))
    with gc_variant(variant), TailRecorder() as recorder:
        simulation = simulate(scenario, progress=False)
    ticks = recorder.arrays()
    collections = np.asarray(recorder.collections, dtype=float).reshape(-1, 3)
    collections = collections[collections[:, 0] >= ticks["start"][0]]  # the run's, not the build's
    row = attribute(ticks, collections, recorder.replans)
    row["collections"] = {int(g): int((collections[:, 2] == g).sum()) for g in (0, 1, 2)}
    row["collection_median_us"] = {
        int(g): 1e6 * float(np.median(np.diff(collections[collections[:, 2] == g, :2])))
        for g in (0, 1, 2)
        if (collections[:, 2] == g).any()
    }
    row["replans"] = len(recorder.replans)
    row["real_time_factor"] = simulation.run["sim_time_s"] / simulation.run["wall_time_s"]
    row["fell"] = bool(simulation.run["fell"])
    return row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["studies/zmp_walking_daqp", "studies/nominal_clf_k_qp_daqp"],
        help="diagrams/STEM",
    )
    parser.add_argument("--seconds", type=float, default=3.0, help="simulated (bench: 3)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument("--output", type=Path, default=Path("results/tick_tail.json"))
    args = parser.parse_args(argv)
    results = []
    for k in range(args.rounds):
        variants = args.variants if k % 2 == 0 else args.variants[::-1]
        for stem in args.scenarios:
            scenario = load_scenario(ROOT / "diagrams" / f"{stem}.yaml")
            for variant in variants:
                load = os.getloadavg()[0]
                row = tail_run(scenario, args.seconds, variant)
                row |= {"scenario": stem, "variant": variant, "round": k, "load_1min": load}
                results.append(row)
                slow, top = row["slow"], row["top1"]
                print(
                    f"{stem} [{variant}] round {k} load {load:.1f}: median "
                    f"{row['wall_median_us']:.0f} us, p99 {row['wall_p99_us']:.0f} us "
                    f"({row['wall_p99_ratio']:.2f}x; CPU {row['cpu_p99_ratio']:.2f}x; "
                    f"ticks that kept their core {row['kept_core_p99_ratio']:.2f}x), "
                    f"collections {row['collections']} "
                    f"(median us {row['collection_median_us']}), "
                    f"preempted ticks {row['preempted']}, RTF {row['real_time_factor']:.2f}\n"
                    f"  slow (> {FACTOR}x) {slow['count']}: first cause {slow['first']}\n"
                    f"  top 1 % of the ticks that kept their core {row['kept_top1']['count']}: "
                    f"first cause {row['kept_top1']['first']}, excess [us] "
                    + ", ".join(f"{p} {v:.0f}" for p, v in row["kept_top1"]["excess_us"].items())
                    + "\n  per contact mode (ticks, median, p99 of those that kept their core"
                    " [us]): "
                    + ", ".join(
                        f"{m}: {n}, {a:.0f}, {b:.0f}" for m, (n, a, b) in row["modes"].items()
                    )
                    + f"\n  top 1 % {top['count']}: with {top['with']}, gc gen "
                    f"{top['gc_generations']}\n  top 1 %'s excess [us]: "
                    + ", ".join(f"{p} {v:.0f}" for p, v in top["excess_us"].items()),
                    flush=True,
                )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(results, indent=1, default=float))
    print("p99 / median per scenario and variant over the rounds:")
    for stem in args.scenarios:
        for variant in args.variants:
            ratios = [r["wall_p99_ratio"] for r in results
                      if r["scenario"] == stem and r["variant"] == variant]  # fmt: skip
            medians = [r["wall_median_us"] for r in results
                       if r["scenario"] == stem and r["variant"] == variant]  # fmt: skip
            print(f"  {stem:32s} {variant:22s} " + " ".join(f"{x:.2f}" for x in ratios)
                  + "  (medians " + " ".join(f"{m:.0f}" for m in medians) + " us)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
