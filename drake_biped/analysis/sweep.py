"""Push-robustness sweeps: a typed sweep file, its runs as pure functions of floats, the rows.

A sweep file (diagrams/sweeps/*.yaml, loaded with `yaml_load_typed` into `Sweep`) names a base
scenario per controller and the pushes to try: a grid or random samples of impulse [N s] x
duration [s] x phase, for each direction (forward +x, backward -x), step and controller. The
phase is where in the pushed step the push starts: `!TimeInStep {}` (a fraction of the step's
single support, for the ZMP walkers) or `!Rho {}` (the human-inspired phase variable rho, the
push injector's phase trigger on the chosen step, eq. 50). A controller may have its own
samples, steps and run end (`SweepController`).

`SweepRunner` builds a base scenario's diagram and simulator once and then runs many pushes on
it, each from a checkpoint of the unpushed walk just before the pushed step (restore the
context, `PushInjector.set_push`, simulate): the same row for the same floats, whatever ran
before on that runner, as from t = 0 (`tests/test_sweep.py`). A run ends at a fall or
`steps_after_push` steps after the push (run.RunMonitor with PushRules, `SweepRunner._monitor`).
Its row (`ROW_FIELDS`) holds the inputs, survived, the fall's time and reason, steps walked
after the push, peak deviations after the push, QP failures and wall time (the one column that
is not deterministic).

Rows go to a CSV file, one line appended and flushed per run: a killed sweep loses at most the
line being written (dropped on resume, `read_rows`), and a resumed sweep skips the keys already
there. CSV rather than Parquet: appending one row is a plain write (Parquet appends need new row
groups or files and a further dependency, pyarrow), and a few thousand rows of a dozen numbers
are small.
"""

import csv
import dataclasses
import itertools
import math
import os
import time
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load, yaml_load_typed
from pydrake.systems.analysis import ApplySimulatorConfig, InitializeParams, Simulator

from drake_biped.analysis.push_compare import MIN_STEP_TIME
from drake_biped.cli import UserInputError, one_line
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.scenario import (
    AtPhase,
    AtTime,
    PushConfig,
    ScenarioError,
    check_keys,
    load_scenario,
)
from drake_biped.tasks.registry import task_entry

DIRECTIONS = {"forward": 1.0, "backward": -1.0}


# ---- the sweep file ----------------------------------------------------------------------------
@dataclasses.dataclass
class TimeInStep:
    """The phase is the fraction of the pushed step's single support elapsed at the push [0, 1]."""


@dataclasses.dataclass
class Rho:
    """The phase is the task's phase variable (rho, eq. 50) at the push: a phase trigger."""


@dataclasses.dataclass
class Grid:
    """Every combination of the lists."""

    impulses: list[float] = dataclasses.field(default_factory=list)  # [N s]
    durations: list[float] = dataclasses.field(default_factory=list)  # [s]
    phases: list[float] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class RandomSamples:
    """`count` pushes drawn uniformly in the ranges ([low, high]) with the sweep's seed."""

    count: int = 0
    impulse: list[float] = dataclasses.field(default_factory=lambda: [0.0, 10.0])  # [N s]
    duration: list[float] = dataclasses.field(default_factory=lambda: [0.05, 0.2])  # [s]
    phase: list[float] = dataclasses.field(default_factory=lambda: [0.0, 1.0])


@dataclasses.dataclass
class SweepController:
    """A controller of the sweep. The pushes and the run's end default to the sweep's own;
    a controller may have its own (a 79.8 kg human-scale robot takes larger impulses, at rho,
    on a later step, with shorter steps than the 28 kg AMBER 3)."""

    name: str = ""  # names the rows and the maps
    scenario: str = ""  # the base scenario file (relative to the repository or absolute)
    phase: TimeInStep | Rho = dataclasses.field(default_factory=TimeInStep)
    samples: Grid | RandomSamples | None = None  # None: the sweep's
    steps: list[int] = dataclasses.field(default_factory=list)  # empty: the sweep's
    steps_after_push: int | None = None  # None: the sweep's
    settle_time: float | None = None  # [s] None: the sweep's
    mark_chapter_push: bool = False  # the chapter's push on this controller's maps


@dataclasses.dataclass
class ChapterPush:
    """The chapter's push, marked on the maps (700 N for 0.05 s at rho = 0.21)."""

    impulse: float = 35.0  # [N s]
    phase: float = 0.21


@dataclasses.dataclass
class Sweep:
    name: str = "sweep"
    controllers: list[SweepController] = dataclasses.field(default_factory=list)
    samples: Grid | RandomSamples = dataclasses.field(default_factory=Grid)
    directions: list[str] = dataclasses.field(default_factory=lambda: ["forward", "backward"])
    steps: list[int] = dataclasses.field(default_factory=lambda: [1])  # the pushed step, from 1
    steps_after_push: int = 1  # the run ends at the end of the single support this many
    # steps after the pushed one (0: the pushed step's), plus settle_time
    settle_time: float = 1.0  # [s]
    # Beside the simulation's fall rule (hip height, a contact off the soles): a torso pitched
    # beyond this after the push is a fall too (a robot on its hip with the torso at 2 rad
    # can stay above the hip threshold for the rest of a short run).
    fall_torso_angle: float = 0.7854  # [rad] (45 deg)
    seed: int = 0
    chapter_push: ChapterPush = dataclasses.field(default_factory=ChapterPush)


class SweepFileError(UserInputError):
    """A sweep file is missing or malformed: the message names the file and the key."""


def load_sweep(path: str | Path) -> Sweep:
    if not Path(path).is_file():
        raise SweepFileError(f"sweep file {str(path)!r} not found")
    try:
        check_keys(yaml_load(filename=str(path)), Sweep)
        sweep = yaml_load_typed(schema=Sweep, filename=str(path))
    except ScenarioError as e:
        raise SweepFileError(f"{path}: {e}") from e
    except (RuntimeError, ValueError, TypeError, AssertionError, yaml.YAMLError) as e:
        raise SweepFileError(f"{path}: {one_line(e)}") from e
    for direction in sweep.directions:
        if direction not in DIRECTIONS:
            raise SweepFileError(
                f"{path}: direction {direction!r} is not one of {list(DIRECTIONS)}"
            )
    if not sweep.controllers:
        raise SweepFileError(f"{path}: no controllers")
    return sweep


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One pushed walk: floats (and names) only, so it crosses processes as it is."""

    controller: str
    direction: str
    step: int
    impulse: float  # [N s]
    duration: float  # [s]
    phase: float

    @property
    def force(self) -> float:
        return DIRECTIONS[self.direction] * self.impulse / self.duration

    @property
    def key(self) -> str:
        return (
            f"{self.controller}|{self.direction}|{self.step}|{self.impulse!r}|"
            f"{self.duration!r}|{self.phase!r}"
        )


def own_settings(sweep: Sweep, c: SweepController) -> tuple:
    """(samples, steps, steps_after_push, settle_time) of controller `c`: its own, else the
    sweep's."""
    return (
        c.samples if c.samples is not None else sweep.samples,
        c.steps or sweep.steps,
        c.steps_after_push if c.steps_after_push is not None else sweep.steps_after_push,
        c.settle_time if c.settle_time is not None else sweep.settle_time,
    )


def _level(index: int, count: int) -> int:
    """A grid value's refinement level: 0 every 4th value and the last, 1 every 2nd, 2 the
    rest."""
    if index % 4 == 0 or index == count - 1:
        return 0
    return 1 if index % 2 == 0 else 2


def _draws(samples, seed: int) -> list[tuple]:
    """(level, impulse, duration, phase) of every push of `samples`."""
    if isinstance(samples, RandomSamples):
        rng = np.random.default_rng(seed)
        s = samples
        return [
            (0, *(float(round(rng.uniform(*r), 6)) for r in (s.impulse, s.duration, s.phase)))
            for _ in range(s.count)
        ]
    n_i, n_p = len(samples.impulses), len(samples.phases)
    return [
        (max(_level(i, n_i), min(j, 1), _level(k, n_p)), float(imp), float(d), float(p))
        for i, imp in enumerate(samples.impulses)
        for j, d in enumerate(samples.durations)
        for k, p in enumerate(samples.phases)
    ]


def sweep_runs(sweep: Sweep) -> list[RunSpec]:
    """Every run of the sweep, in a fixed order, coarse to fine: first a coarse grid (every
    4th impulse and phase and the last ones, the first duration and pushed step, both
    directions), then the grid halved, then the rest, so that a sweep stopped early has a
    coarse map of the whole range; the controllers alternate, so that it has rows of each."""
    ordered = []
    for c in sweep.controllers:
        samples, steps, _, _ = own_settings(sweep, c)
        runs = [
            (max(level, min(s, 1)), RunSpec(c.name, direction, step, impulse, duration, phase))
            for s, step in enumerate(steps)
            for level, impulse, duration, phase in _draws(samples, sweep.seed)
            for direction in sweep.directions
        ]
        runs.sort(key=lambda run: run[0])  # stable: the order above within a level
        ordered.append([spec for _, spec in runs])
    return [spec for group in itertools.zip_longest(*ordered) for spec in group if spec is not None]


# ---- one run -----------------------------------------------------------------------------------
ROW_FIELDS = (
    "key",
    "controller",
    "direction",
    "step",
    "impulse",
    "duration",
    "phase",
    "force",
    "push_time",  # [s] (NaN: a phase trigger that never fired)
    "survived",  # 1 or 0
    "fall_time",  # [s], NaN when it survived
    "fall_reason",
    "steps_after_push",  # single supports completed after the push, up to the end or the fall
    "peak_hip_velocity_deviation",  # max |hip x velocity - its value at the push| after it [m/s]
    "peak_torso_angle",  # max |torso pitch| after the push [rad]
    "peak_angular_momentum",  # max |centroidal angular momentum| after the push (NaN: not logged)
    "qp_failures",
    "sim_time",  # [s] simulated
    "wall_time",  # [s] (not deterministic)
    "error",  # the exception of a run that raised ('' otherwise)
)


class SweepRunner:
    """A base scenario's diagram and simulator, built once, for many pushed runs.

    Runs are deterministic, so every run that pushes step N walks the same unpushed walk up to
    its push: with `checkpoint` (the default) the runner simulates that walk once per step,
    up to just before the step's earliest push (a ZMP walker: 2 ticks before the pushed single
    support starts, and on from there to 2 ticks before each push time it is asked for; a
    human-inspired walker: the touchdown that starts step N, where rho is 0), keeps a clone
    of the whole context (the plant's, the controller's and the injector's state and
    parameters) and starts each run from it: restore, `PushInjector.set_push`,
    simulate the push and what follows. The row is the same as the run's from t = 0
    (`tests/test_sweep.py`), bit for bit but the wall time.

    Args:
        scenario_path: the base scenario (a walking task; its own push is replaced).
        phase: TimeInStep (the push at a time) or Rho (at a phase of the task).
        steps_after_push, settle_time: a run that does not fall ends at the end of the step
            `steps_after_push` steps after the pushed one (a ZMP walker: of its single support;
            a human-inspired walker: at its touchdown), plus `settle_time` [s].
        fall_torso_angle: a torso pitch beyond this [rad] after the push counts as a fall.
        checkpoint: start each run from the step's checkpoint (False: from t = 0).
    """

    def __init__(
        self,
        scenario_path: str | Path,
        phase,
        steps_after_push: int,
        settle_time: float = 0.0,
        fall_torso_angle: float = np.inf,
        checkpoint: bool = True,
    ):
        from drake_biped.diagram import build_diagram  # pydrake systems: built where they run

        scenario = load_scenario(scenario_path)
        self.by_rho = isinstance(phase, Rho)
        # A placeholder push that never starts, so that the diagram has its injector; each run
        # sets its own.
        trigger = AtPhase(tau=math.inf) if self.by_rho else AtTime(time=math.inf)
        push = PushConfig(force=1.0, trigger=trigger, duration=0.0, height=scenario.push.height)
        # Only what `_judge` reads is logged (the trajectory is the same bits with fewer
        # loggers, tests/test_loop_logging.py; about 10 % less CPU per run).
        judged = ["state", "diagnostics", *task_entry(scenario.task).judged_outputs]
        logging = dataclasses.replace(scenario.logging, signals=judged)
        self.scenario = dataclasses.replace(scenario, push=push, logging=logging)
        self.steps_after_push, self.settle_time = steps_after_push, settle_time
        self.fall_torso_angle = fall_torso_angle
        self.use_checkpoint = checkpoint
        self.built = build_diagram(self.scenario)
        self.injector = self.built.diagram.GetSubsystemByName("push_injector")
        self.simulator = Simulator(self.built.diagram)
        ApplySimulatorConfig(self.scenario.simulator_config, self.simulator)
        self.period = self.scenario.controller.period
        self.schedule = self.built.schedule
        # A task that counts its steps (human-inspired walking; the monitor reads the count).
        self._counts_steps = task_entry(self.scenario.task).step_output is not None
        if self.schedule is None and not self._counts_steps:
            raise ValueError(f"{scenario_path}: a sweep needs a walking task")
        if self.by_rho != (self.schedule is None):
            kind = "!Rho {}" if self.schedule is None else "!TimeInStep {}"
            raise ValueError(f"{scenario_path}: this task's pushes take phase: {kind}")
        self.singles = (
            [p for p in self.schedule.phases if p.kind == "single"] if self.schedule else []
        )
        nq = self.built.plant.num_positions()
        names = self.built.plant.GetPositionNames(add_model_instance_prefix=False)
        self._vx = nq + names.index("base_x")
        self._pitch = names.index("base_qz")
        self._checkpoints: dict[int, tuple] = {}  # step -> (context clone, initialized)
        self._phase_checkpoints: dict[tuple, tuple] = {}  # (step, tick) -> the same

    def run(self, spec: RunSpec) -> dict:
        """The row of one pushed walk; a run that raises gives a row with its error."""
        wall = time.perf_counter()
        row = {f: math.nan for f in ROW_FIELDS}
        row.update(dataclasses.asdict(spec), key=spec.key, force=spec.force, error="")
        row["fall_reason"] = ""
        try:
            row.update(self._simulate(spec))
        except Exception as e:  # recorded with the row; the sweep goes on
            row["error"] = f"{type(e).__name__}: {e}".replace("\n", " ")[:500]
        row["wall_time"] = time.perf_counter() - wall
        return row

    def _monitor(self, end: float, step: int, **rules):
        """The run's monitor (run.RunMonitor), set on the simulator: a fall, or the run's end.

        A fall is the simulation's rule (hip below metrics.fall_hip_height, a contact off the
        soles) or, after the push, a torso pitched beyond the runner's `fall_torso_angle`. A
        human-inspired walk's run ends `settle_time` after touchdown 1 + steps_after_push (the
        first ends the pushed step); one that has not got there within MAX_STEP_TIME per
        touchdown of the push has stalled (a fall). A ZMP walker's run ends at `end`."""
        from drake_biped.run import PushRules, RunMonitor  # (as build_diagram: where they run)

        needed = 1 + self.steps_after_push
        push = PushRules(
            step=step,
            touchdowns=needed,
            min_step_time=MIN_STEP_TIME,
            settle_time=self.settle_time,
            stall_time=MAX_STEP_TIME * needed,
            fall_torso_angle=self.fall_torso_angle,
            **rules,
        )
        monitor = RunMonitor(self.built, end, progress=False, push=push)
        self.simulator.set_monitor(monitor)
        return monitor

    def _check_step(self, step: int) -> None:
        if self.schedule is not None and not 1 <= step <= len(self.singles):
            raise ValueError(f"step {step} is not one of the walk's 1..{len(self.singles)}")
        if self.schedule is None and not step >= 0:
            raise ValueError(f"step {step} is not a step count (>= 0)")

    def _start(self, context) -> None:
        """The walk's initial state at t = 0, logs empty, no push."""
        self.built.diagram.SetDefaultContext(context)
        context.SetTime(0.0)
        self.built.set_initial_state(context)
        self._clear_logs(context)

    def _clear_logs(self, context) -> None:
        for logger in self.built.loggers.values():
            logger.FindMutableLog(context).Clear()

    def _simulate(self, spec: RunSpec) -> dict:
        self._check_step(spec.step)
        context = self.simulator.get_mutable_context()
        initialized, last_rise, t_push = False, -np.inf, None
        if not self.by_rho:
            pushed = self.singles[spec.step - 1]
            t_push = pushed.t_start + spec.phase * pushed.duration
        if self.use_checkpoint:
            saved, initialized = self._checkpoint(spec.step, t_push)
            context.SetTimeStateAndParametersFrom(saved)
            if initialized and self._counts_steps:  # the count rose to the step here
                last_rise = saved.get_time()
            self._clear_logs(context)
        else:
            self._start(context)
        if self.by_rho:
            self.injector.set_push(
                context, spec.force, spec.duration, tau=spec.phase, step=spec.step
            )
            # Bounds a run only: the monitor ends it first (steps, a fall, a stall).
            end = (spec.step + 2 + 2 * self.steps_after_push) * MAX_STEP_TIME + self.settle_time
        else:
            self.injector.set_push(context, spec.force, spec.duration, time=t_push)
            later = self.singles[spec.step - 1 + self.steps_after_push :][:1]
            end = (later[0] if later else self.singles[-1]).t_end + self.settle_time
        monitor = self._monitor(end, spec.step, last_rise=last_rise)
        # A restored context has had its initialization events (the controller's first tick,
        # the planner's first plan): only the walk's start runs them.
        self.simulator.Initialize(InitializeParams(suppress_initialization_events=initialized))
        self.simulator.AdvanceTo(end)
        if monitor.unpushed:
            raise RuntimeError(
                f"the push never started (phase {spec.phase} not reached on step {spec.step})"
            )
        return self._judge(context, monitor.fall, spec, monitor.touchdowns)

    def _checkpoint(self, step: int, t_push: float | None = None) -> tuple:
        """(a clone of the unpushed walk's context before a push on step `step`, whether it
        was initialized): the step's checkpoint, or with a push time (a time trigger) one 2
        ticks before it, walked from the latest earlier one of that step; each simulated on the
        first run that needs it."""
        base = self._step_checkpoint(step)
        if t_push is None:
            return base
        tick = math.floor(t_push / self.period + 1e-6) - 2
        until = tick * self.period
        if until <= base[0].get_time():
            return base
        if (step, tick) not in self._phase_checkpoints:
            earlier = [k for k in self._phase_checkpoints if k[0] == step and k[1] < tick]
            start = self._phase_checkpoints[max(earlier)] if earlier else base
            context = self.simulator.get_mutable_context()
            context.SetTimeStateAndParametersFrom(start[0])  # its push never starts
            monitor = self._monitor(until, step)
            self.simulator.Initialize(InitializeParams(suppress_initialization_events=start[1]))
            self.simulator.AdvanceTo(until)
            if monitor.fall is not None:
                raise RuntimeError(f"the unpushed walk fell before {until} s: {monitor.fall}")
            self._clear_logs(context)
            self._phase_checkpoints[(step, tick)] = (context.Clone(), True)
        return self._phase_checkpoints[(step, tick)]

    def _step_checkpoint(self, step: int) -> tuple:
        """(a clone of the unpushed walk's context just before step `step`'s earliest push,
        whether it was initialized), simulated on the first run of that step."""
        if step in self._checkpoints:
            return self._checkpoints[step]
        context = self.simulator.get_mutable_context()
        self._start(context)
        if self.by_rho:
            self.injector.set_push(context, 0.0, 0.0, tau=math.inf)
            until, initial = step * MAX_STEP_TIME, step == 0
        else:
            self.injector.set_push(context, 0.0, 0.0, time=math.inf)
            until = self.singles[step - 1].t_start - 2 * self.period
            initial = until <= 0.0
        if not initial:  # else nothing to walk before the push: the start itself
            monitor = self._monitor(until, step, until_step=self.by_rho)
            self.simulator.Initialize()
            self.simulator.AdvanceTo(until)
            if monitor.fall is not None:
                raise RuntimeError(f"the unpushed walk fell before step {step}: {monitor.fall}")
            if self.by_rho and not monitor.reached:
                raise RuntimeError(f"the unpushed walk did not reach step {step} by {until} s")
        self._clear_logs(context)  # a run clears them anyway: a smaller clone
        saved = (context.Clone(), not initial)
        self._checkpoints[step] = saved
        return saved

    def _judge(self, context, fall, spec: RunSpec, touchdowns: int) -> dict:
        own = self.injector.GetMyContextFromRoot(context)
        t_push = self.injector.start_time(own)
        if np.isnan(t_push):
            raise RuntimeError(f"the push never started (the run ended before step {spec.step})")
        state = self.built.loggers["state"].FindLog(context)
        t, x = state.sample_times(), state.data()
        after = t >= t_push
        peak = {"peak_hip_velocity_deviation": math.nan, "peak_torso_angle": math.nan}
        if after.any():
            vx = x[self._vx]
            v_push = vx[np.argmax(after)]
            peak["peak_hip_velocity_deviation"] = float(np.max(np.abs(vx[after] - v_push)))
            pitch = np.abs(x[self._pitch])
            peak["peak_torso_angle"] = float(np.max(pitch[after]))
            tipped = np.flatnonzero(after & (pitch > self.fall_torso_angle))
            if len(tipped) and (fall is None or t[tipped[0]] < fall["time"]):
                angle = self.fall_torso_angle
                fall = {"time": float(t[tipped[0]]), "reason": f"torso pitch beyond {angle} rad"}
        momentum = math.nan
        if "centroidal_momentum" in self.built.loggers and after.any():
            log = self.built.loggers["centroidal_momentum"].FindLog(context)
            k, k_after = log.data()[0], log.sample_times() >= t_push
            momentum = float(np.max(np.abs(k[k_after])))
        t_stop = fall["time"] if fall else context.get_time()
        diagnostics = self.built.loggers["diagnostics"].FindLog(context).data()
        failures = diagnostics[DIAGNOSTICS.index("num_failures")]
        if self.schedule is not None:
            steps = sum(1 for p in self.singles if t_push < p.t_end <= t_stop)
        else:  # touchdowns after the push (the first ends the pushed step)
            steps = touchdowns
        return {
            "push_time": float(t_push),
            "survived": 0 if fall else 1,
            "fall_time": float(fall["time"]) if fall else math.nan,
            "fall_reason": fall["reason"] if fall else "",
            "steps_after_push": steps,
            **peak,
            "peak_angular_momentum": momentum,
            "qp_failures": int(failures[-1]) if len(failures) else 0,
            "sim_time": float(context.get_time()),
        }


# A human-inspired step takes 0.55 s (models/gaits/amber3_human.yaml): a pushed walk that has
# not made its steps within this per step of the push has stalled (push_bisection's rule).
MAX_STEP_TIME = 2.0  # [s]


# ---- the results file --------------------------------------------------------------------------
def read_rows(path: Path) -> list[dict]:
    """The complete rows of a results file; a partly written last line (a killed sweep) is cut
    off the file, so that appending goes on from a whole line."""
    path = Path(path)
    if not path.exists():
        return []
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with open(path, "r+b") as f:
            f.truncate(data.rfind(b"\n") + 1)
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class RowWriter:
    """Appends rows to the CSV file, each flushed and synced as it arrives."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._file = open(self.path, "a", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=ROW_FIELDS)
        if new:
            self._writer.writeheader()
            self._file.flush()

    def write(self, row: dict) -> None:
        self._writer.writerow({f: _cell(row[f]) for f in ROW_FIELDS})
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()


def _cell(value):
    return repr(value) if isinstance(value, float) else value


def pending_runs(sweep: Sweep, results: Path) -> list[RunSpec]:
    """The sweep's runs that have no row in `results` yet."""
    done = {row["key"] for row in read_rows(results)}
    return [spec for spec in sweep_runs(sweep) if spec.key not in done]


def controller_of(sweep: Sweep, name: str) -> SweepController:
    return next(c for c in sweep.controllers if c.name == name)
