"""The controller tick taken apart: per controller and QP backend, in the closed loop and in a
tight loop, with the plant's share of the loop measured in the same run.

`TickProfiler` times the tick's pieces by wrapping, for the length of a `with` block, the methods
that do them (class attributes: installed before the diagram is built, so the controller's
events pick them up):

- evaluate: `RobotModel.evaluate` (M, bias, Jacobians, COM of the state);
- assemble: the QP's coefficients (`ClfQp.assemble`, or `UnifiedQp.assemble`, which embeds it);
- update: `ParametricQp.update` (UpdateCoefficients, or DAQP's scaling);
- solve: `ParametricQp.solve` (the backend's call, the fallback included);
- bookkeeping: the rest of `QpController._tick` (the task's plan, outputs, state writes,
  diagnostics).

Only calls inside a controller tick count (the separate LIPM-MPC planner's QP is not the tick's).
Each wrapper adds about a microsecond. Each tick's involuntary context switches (getrusage of
the thread, outside the tick's time) tell the ticks that lost their core to another process: on
a shared machine they make the wall clock's tail (diagrams/studies/tick_tail.py), so the
summary gives the p99 of the other ticks beside that of all. Closed loop: the scenario
simulated (figures off); its wall time less the ticks' is the rest of the loop, per plant step
(the contact solver, the planner, the sensors, the loggers); right after, in the same process,
the bare plant's step time (`bare_plant_step`: the plant alone, the run's torques replayed).
Tight loop: the tick alone on fixed inputs (`fixed_input_context`: the start pose at t = 0.5
s), its working set in cache; closed / tight is the cold-cache factor.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import resource
import time

import numpy as np

from drake_biped.control.clf_qp import ClfQp
from drake_biped.control.qp import ParametricQp
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.unified_qp import UnifiedQp
from drake_biped.systems.qp_controller import QpController

PIECES = ("evaluate", "assemble", "update", "solve")
TICK_COLUMNS = ("tick", *PIECES, "bookkeeping")  # tick_stats's
BARE_PLANT_SECONDS = 2.0  # the bare plant's replay (bare_plant_step)


class TickProfiler:
    """Per-tick times [s] of the tick and its pieces, while active (a context manager)."""

    def __init__(self):
        self.ticks: list[dict[str, float]] = []
        self._current: dict[str, float] | None = None
        self._depth = dict.fromkeys(PIECES, 0)
        self._patches = [
            (RobotModel, "evaluate", "evaluate"),
            (ClfQp, "assemble", "assemble"),
            (UnifiedQp, "assemble", "assemble"),
            (ParametricQp, "update", "update"),
            (ParametricQp, "solve", "solve"),
        ]
        self._saved = []

    def _timed(self, piece: str, method):
        @functools.wraps(method)
        def wrapper(*args, **kwargs):
            if self._current is None or self._depth[piece]:  # outside a tick, or nested
                return method(*args, **kwargs)
            self._depth[piece] += 1
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                self._current[piece] += time.perf_counter() - start
                self._depth[piece] -= 1

        return wrapper

    def _tick(self, method):
        thread = getattr(resource, "RUSAGE_THREAD", resource.RUSAGE_SELF)

        @functools.wraps(method)
        def wrapper(controller, context, discrete_state):
            self._current = dict.fromkeys(PIECES, 0.0)
            switches = resource.getrusage(thread).ru_nivcsw  # 0.7 us
            start = time.perf_counter()
            try:
                return method(controller, context, discrete_state)
            finally:
                self._current["tick"] = time.perf_counter() - start
                self._current["switches"] = resource.getrusage(thread).ru_nivcsw - switches
                self.ticks.append(self._current)
                self._current = None

        return wrapper

    def __enter__(self):
        for cls, name, piece in self._patches:
            method = cls.__dict__[name]
            self._saved.append((cls, name, method))
            setattr(cls, name, self._timed(piece, method))
        method = QpController.__dict__["_tick"]
        self._saved.append((QpController, "_tick", method))
        QpController._tick = self._tick(method)
        return self

    def __exit__(self, *exc):
        for cls, name, method in reversed(self._saved):
            setattr(cls, name, method)
        self._saved.clear()

    def summary(self, skip: int = 1) -> dict[str, float]:
        """Median and p99 of the tick, and each piece's median [us] (bookkeeping: the rest);
        the ticks that lost their core (an involuntary context switch during the tick: the
        kernel ran another process): their share, and the p99 of the others."""
        ticks = self.ticks[skip:] or self.ticks
        total = np.array([t["tick"] for t in ticks])
        off = np.array([t["switches"] > 0 for t in ticks])
        row = {
            "tick_median_us": 1e6 * float(np.median(total)),
            "tick_p99_us": 1e6 * float(np.percentile(total, 99)),
            "off_core_fraction": float(np.mean(off)),
        }
        kept = total[~off]
        row["on_core_p99_us"] = 1e6 * float(np.percentile(kept, 99)) if len(kept) else np.nan
        rest = total.copy()
        for piece in PIECES:
            values = np.array([t[piece] for t in ticks])
            row[f"{piece}_us"] = 1e6 * float(np.median(values))
            rest -= values
        row["bookkeeping_us"] = 1e6 * float(np.median(rest))
        return row


@contextlib.contextmanager
def patched(*patches):
    """Each (owner, name, value) of `patches` set on its owner (a class, a module) for the
    block, the old values put back after."""
    saved = [(owner, name, getattr(owner, name)) for owner, name, _ in patches]
    try:
        for owner, name, value in patches:
            setattr(owner, name, value)
        yield
    finally:
        for owner, name, value in reversed(saved):
            setattr(owner, name, value)


@contextlib.contextmanager
def profiled(*patches):
    """A TickProfiler over the block (yielded), `patches` (as `patched`) set before it: a
    patched QpController._tick runs inside the profiler's wrapper (its time is the tick's), a
    patched registry maker builds the task of a diagram built in the block."""
    with patched(*patches), TickProfiler() as profiler:
        yield profiler


def tick_stats(ticks: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    """Of `ticks` (TickProfiler.ticks), per TICK_COLUMNS (bookkeeping: the tick less its
    pieces) the median and the 10th percentile ("median", "p10") [us]: the A/B studies' figures
    (other jobs only ever add time)."""
    times = {"tick": np.array([t["tick"] for t in ticks])}
    times |= {piece: np.array([t[piece] for t in ticks]) for piece in PIECES}
    times["bookkeeping"] = times["tick"] - sum(times[piece] for piece in PIECES)
    return {
        name: {"median": 1e6 * float(np.median(v)), "p10": 1e6 * float(np.percentile(v, 10))}
        for name, v in times.items()
    }


def add_round(rounds: dict[str, dict[str, list[dict]]], k: int, stem: str, row: dict) -> None:
    """Round `k`'s row ({"old": tick_stats, "new": tick_stats}) of scenario `stem` appended to
    `rounds` (ab_markdown's input), its tick medians printed as the round ends."""
    for version in ("old", "new"):
        rounds[stem][version].append(row[version])
    print(
        f"round {k} {stem}: tick median old {row['old']['tick']['median']:.0f}"
        f" new {row['new']['tick']['median']:.0f} us",
        flush=True,
    )


def ab_markdown(rounds: dict[str, dict[str, list[dict]]]) -> str:
    """The A/B studies' table: per scenario (`rounds`' keys, each {"old": [...], "new": [...]},
    a `tick_stats` a round) and statistic, per TICK_COLUMNS the median over the rounds, old /
    new [us]."""
    lines = [
        "| scenario | statistic | " + " | ".join(TICK_COLUMNS) + " |",
        "|---|---|" + "---|" * len(TICK_COLUMNS),
    ]
    for stem, versions in rounds.items():
        for stat in ("median", "p10"):
            cells = (
                " / ".join(
                    f"{np.median([r[name][stat] for r in versions[v]]):.0f}" for v in ("old", "new")
                )
                for name in TICK_COLUMNS
            )
            lines.append(f"| {stem} | {stat} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def with_solver(scenario, solver: str):
    qp = dataclasses.replace(scenario.controller.qp, solver=solver)
    return dataclasses.replace(scenario, controller=dataclasses.replace(scenario.controller, qp=qp))


def _fallbacks(controller) -> int:
    qps = getattr(getattr(controller.task, "qp", None), "_qps", {})
    return int(sum(qp.num_fallbacks for qp in qps.values()))


def closed_loop(scenario, duration: float, folder=None) -> dict:
    """The scenario's first `duration` s simulated with the tick profiled (its record, figures
    off, written to `folder` when given: apps/compare_runs.py compares two backends' walks)."""
    from drake_biped.run import save_record, simulate

    scenario = dataclasses.replace(scenario, duration=min(duration, scenario.duration))
    with TickProfiler() as profiler:
        simulation = simulate(scenario, progress=False)
    wall = simulation.run["wall_time_s"]  # the simulation alone, not the diagram's build
    if folder is not None:
        save_record(scenario, simulation, folder, save_figures=False)
    controller = simulation.built.controller
    log = simulation.log
    sim_time = float(log.t[-1]) if len(log.t) else scenario.duration
    steps = max(1, round(sim_time / scenario.plant_config.time_step))
    tick_total = sum(t["tick"] for t in profiler.ticks)
    row = profiler.summary()
    # The rest of the loop per plant step (contact solver, planner, sensors, loggers), and the
    # bare plant's step measured right after, in the same process.
    row["rest_of_loop_us"] = 1e6 * (wall - tick_total) / steps
    row["plant_step_us"] = bare_plant_step(scenario, log, min(sim_time, BARE_PLANT_SECONDS))
    row["tick_per_plant_step"] = row["tick_median_us"] / row["plant_step_us"]
    row["sim_time_s"] = sim_time
    row["real_time_factor"] = sim_time / wall
    row["qp_failures"] = int(log.diagnostic("num_failures")[-1])
    row["fallbacks"] = _fallbacks(controller)
    row["fell"] = bool(simulation.run["fell"])
    return row


def fixed_input_context(built, t: float):
    """The controller of a built diagram and a context of it with its inputs fixed at the start
    pose at rest at time t [s] (both soles loaded, the COM reference at the start): the tick's
    input for a tight loop. Self-contained (numpy alone): apps/bench_versions.py runs its
    source against other versions of the package."""
    import numpy as np

    c = built.controller
    ctx = c.CreateDefaultContext()
    ctx.SetTime(t)
    c.GetInputPort("robot_state").FixValue(
        ctx, np.concatenate([built.initial_positions, np.zeros(c.robot.nv)])
    )
    if c.HasInputPort("foot_wrench"):
        c.GetInputPort("foot_wrench").FixValue(ctx, [0, 270, 0, 0, 0, 0])
    if c.HasInputPort("com_reference"):
        c.GetInputPort("com_reference").FixValue(ctx, [built.initial_positions[0], 0, 0])
    return c, ctx


def tight_loop(scenario, ticks: int, t: float = 0.5) -> dict:
    """The controller's tick alone, `ticks` times on fixed inputs at time `t` [s]."""
    from drake_biped.diagram import build_diagram

    with TickProfiler() as profiler:
        c, ctx = fixed_input_context(build_diagram(scenario), t)
        for _ in range(ticks):
            ctx.SetTime(t)  # invalidates the cached update: every Eval recomputes the tick
            c.EvalUniquePeriodicDiscreteUpdate(ctx)
    return profiler.summary(skip=ticks // 10)


def replay_plant(scenario, log, times, add=None):
    """The scenario's plant (and ground, contact model, time step, integrator settings) with the
    closed loop's torques replayed from its log at `times` (the log's first len(times) ticks,
    each held over its tick: TrajectorySource, no Python in the loop), from the run's initial
    state; `add`(builder, plant) adds further systems before the diagram is built
    (diagrams/studies/loop_unattributed.py). Returns (simulator, plant), not yet initialized
    (a monitor may still be set)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from drake_biped.plant import add_simulation_plant

    builder = DiagramBuilder()
    plant, _, _ = add_simulation_plant(builder, scenario.model, scenario.plant_config)
    times = np.asarray(times, dtype=float)
    if len(times) < 2:
        raise ValueError("replay_plant: fewer than two ticks to replay")
    u = np.asarray(log.u)[: len(times)]
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, u.T)))
    builder.Connect(source.get_output_port(), plant.get_actuation_input_port())
    if add is not None:
        add(builder, plant)
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    context.SetTime(float(times[0]))
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, log.q[0])
    plant.SetVelocities(plant_context, log.v[0])
    return simulator, plant


def bare_plant_step(scenario, log, duration: float, clock=time.perf_counter) -> float:
    """The simulation plant's step time alone [us]: the closed loop's first `duration` s
    replayed on the bare plant (`replay_plant`). Open loop, the replay drifts from the run (a
    biped is unstable): the contact solver's work is that of a standing or walking robot only
    while it stays close, so keep `duration` short (a few seconds). `clock`: wall time by
    default (time.process_time: this process's CPU time, bench/loop.py)."""
    t = np.asarray(log.t, dtype=float)
    times = t[t <= t[0] + duration + 1e-9]
    simulator, _ = replay_plant(scenario, log, times)
    simulator.Initialize()
    start = clock()
    simulator.AdvanceTo(float(times[-1]))
    wall = clock() - start
    steps = max(1, round((times[-1] - times[0]) / scenario.plant_config.time_step))
    return 1e6 * wall / steps


# (controller label, scenario file stem, simulated seconds): the 10 s walks whole.
TICK_BENCH = (("CLF-QP, standing", "stand", 2.0), ("CLF-QP, ZMP walk", "zmp_walking", 10.0),
              ("unified QP", "unified_qp", 10.0),
              ("human-inspired CLF-QP, set B", "human_walking", 10.0),
              ("CLF-K-QP, set B", "nominal_clf_k_qp", 10.0))  # fmt: skip
BACKENDS = ("clarabel", "daqp", "osqp")


def bench_ticks(
    runs=TICK_BENCH, backends=BACKENDS, output=None, tight_ticks: int = 2000, scale: float = 1.0
) -> list[dict]:
    """Every controller with every backend, closed loop then tight loop, back to back in this
    one process (the backends of one controller run one after another, so they share the
    machine's load). `scale` shortens the simulated time (e.g. 0.2 for a quick look)."""
    import os
    from pathlib import Path

    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.scenario import load_scenario

    rows = []
    for label, stem, duration in runs:
        base = load_scenario(DIAGRAMS / f"{stem}.yaml")
        for backend in backends:
            scenario = with_solver(base, backend)
            folder = None if output is None else Path(output) / f"{stem}_{backend}"
            load = os.getloadavg()[0]
            closed = closed_loop(scenario, duration * scale, folder)
            tight = tight_loop(scenario, tight_ticks)
            rows.append(
                {"controller": label, "scenario": stem, "backend": backend, "load_1min": load}
                | {f"closed_{k}": v for k, v in closed.items()}
                | {f"tight_{k}": v for k, v in tight.items()}
            )
    return rows


def backends_markdown(rows: list[dict]) -> str:
    """The backend comparison on the recorded QPs (bench/qp_backends.compare_backends)."""
    lines = [
        "| backend | QPs | failures | median / p99 per solve [us] | largest relative "
        "difference from Clarabel's x |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['backend']} | {r['qps']} | {r['failures']} | {r['median_us']:.0f} / "
            f"{r['p99_us']:.0f} | {r['max_rel_diff_vs_clarabel']:.1e} |"
        )
    return "\n".join(lines) + "\n"


def timing_markdown(rows: list[dict], command: str, backend_rows=None) -> str:
    """The README's timing tables from `bench_ticks` rows (and `compare_backends` rows)."""
    loads = [r["load_1min"] for r in rows]
    lines = []
    if backend_rows:
        lines += [
            "The controllers' QPs recorded in the closed loop (`tests/data/qp_snapshots.npz`: "
            "every 25th QP of the stand, the ZMP walk with its planner, the unified QP), each "
            "solved by every installed backend in order, warm-started from the previous one "
            "where the backend has a warm start (quadprog and ProxSuite are not dependencies: "
            "`pip install quadprog proxsuite` to include them; quadprog gets DAQP's scaling):",
            "",
            backends_markdown(backend_rows),
        ]
    # Above one job per core (this one included) the times wait for a core.
    shared = max(loads) > 1.5
    conditions = (
        "shared with other jobs: the absolute times are inflated and noisy"
        if shared
        else "no other job: this run alone"
    )
    lines += [
        f"Measured by `{command}` (writes this section) on the 2-core machine under a 1-minute "
        f"load average of {min(loads):.1f} to {max(loads):.1f} ({conditions}; the backends of "
        "one controller ran back to back in one process, so compare within a controller). "
        "Medians [us]; closed loop unless marked tight (the tick alone on fixed inputs).",
        "",
        "| controller | backend | tick median / p99 (p99 of the ticks that kept their core; "
        "share that lost it) | evaluate | assemble | update | solve | "
        "bookkeeping | bare plant step | rest of loop per step | tick / plant step | real-time "
        "factor (sim s) | QP failures | fallbacks | tight: tick, evaluate, assemble, update, "
        "solve | cold-cache factor |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['controller']} | {r['backend']} | {r['closed_tick_median_us']:.0f} / "
            f"{r['closed_tick_p99_us']:.0f} ({r['closed_on_core_p99_us']:.0f}; "
            f"{100 * r['closed_off_core_fraction']:.1f} %) | {r['closed_evaluate_us']:.0f} | "
            f"{r['closed_assemble_us']:.0f} | {r['closed_update_us']:.0f} | "
            f"{r['closed_solve_us']:.0f} | {r['closed_bookkeeping_us']:.0f} | "
            f"{r['closed_plant_step_us']:.0f} | {r['closed_rest_of_loop_us']:.0f} | "
            f"{r['closed_tick_per_plant_step']:.2f} | "
            f"{r['closed_real_time_factor']:.2f} ({r['closed_sim_time_s']:.1f}) | "
            f"{r['closed_qp_failures']}{', fell' if r['closed_fell'] else ''} | "
            f"{r['closed_fallbacks']} | {r['tight_tick_median_us']:.0f}, "
            f"{r['tight_evaluate_us']:.0f}, {r['tight_assemble_us']:.0f}, "
            f"{r['tight_update_us']:.0f}, {r['tight_solve_us']:.0f} | "
            f"{r['closed_tick_median_us'] / r['tight_tick_median_us']:.1f} |"
        )
    return "\n".join(lines) + "\n"


TIMING_BEGIN = "<!-- timing: written by apps/bench.py --readme README.md -->"
TIMING_END = "<!-- end of timing -->"


def replace_section(text: str, body: str) -> str:
    """`text` with what lies between TIMING_BEGIN and TIMING_END replaced by `body`."""
    start, end = text.index(TIMING_BEGIN) + len(TIMING_BEGIN), text.index(TIMING_END)
    return text[:start] + "\n" + body + text[end:]
