"""Runs a scenario: `simulate` builds and simulates (progress, fall detection) and returns the
log; `save_record` writes the record, judges it (judge.py) and plots it (figures.py) from the
log and the scenario; `run_scenario` does both."""

from __future__ import annotations

import dataclasses
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from drake_biped.analysis import figures
from drake_biped.analysis.diagram_picture import save_diagram_png
from drake_biped.analysis.judge import judge, run_geometry, summarize
from drake_biped.analysis.records import RunLog, collect_log, write_summary
from drake_biped.diagram import BuiltDiagram, Visualize, build_diagram
from drake_biped.scenario import Scenario
from drake_biped.tasks.registry import task_entry

PROGRESS_EVERY = 1.0  # [s] of simulated time between progress lines
_SUCCEEDED = EventStatus.Succeeded()  # (returned by value: one for every step)


@dataclasses.dataclass
class Simulation:
    """A simulated scenario: its diagram, its log, and how the run went (`run`: sim_time_s,
    wall_time_s, fell, fall, stopped_early); the static Meshcat page when visualized."""

    built: BuiltDiagram
    log: RunLog
    run: dict
    meshcat_html: str | None = None


@dataclasses.dataclass
class RunResult:
    output_dir: Path
    log: RunLog
    summary: dict
    built: BuiltDiagram


@dataclasses.dataclass(frozen=True)
class PushRules:
    """How a pushed walk ends besides a fall (RunMonitor), for the sweeps and the bisection.

    After the push (the push injector's start time) a torso pitched beyond `fall_torso_angle`
    is a fall. A walk that counts its steps (the task's step_output: human-inspired walking)
    counts touchdowns after the push: a rise of the count at least `min_step_time` after the
    previous rise (push_compare.MIN_STEP_TIME: why); the first ends the pushed step. The run
    ends `settle_time` after touchdown number `touchdowns`; one that has not got there within
    `stall_time` of the push has stalled (a fall); one whose count passed `step` without the
    push (rho not reached on that step) ends `unpushed`. With `until_step` (a checkpoint's
    unpushed walk) the run ends where the count reaches `step`, nothing else checked.
    """

    step: int  # the pushed step (of a counted walk: the count at which the push is due)
    touchdowns: int  # after the push, to the run's end (the first ends the pushed step)
    min_step_time: float  # [s]
    settle_time: float = 0.0  # [s]
    stall_time: float = math.inf  # [s] after the push
    fall_torso_angle: float = math.inf  # [rad]
    last_rise: float = -math.inf  # [s] the count's last rise before the run (a checkpoint's)
    until_step: bool = False


class RunMonitor:
    """The simulator's monitor of a run (it is called after every plant step): stops the run at
    a fall, hip below metrics.fall_hip_height or a contact on a body other than the soles, and
    prints progress on long runs; with `push` (PushRules) it also ends a pushed walk.

    After the run: `fall` ({"time", "reason"}, None without one); with push rules also
    `touchdowns` (after the push, counted walks), `done` (ended at the rules' end), `unpushed`
    and `reached` (until_step).
    """

    def __init__(
        self,
        built: BuiltDiagram,
        duration: float = 0.0,
        progress: bool = False,
        push: PushRules | None = None,
    ):
        self.built, self.duration, self.progress, self.push = built, duration, progress, push
        self.fall: dict | None = None
        self.touchdowns, self.done, self.unpushed, self.reached = 0, False, False, False
        self._next_report = PROGRESS_EVERY
        self._start = time.perf_counter()
        plant = built.plant
        self._plant = plant
        self._base_z = plant.GetJointByName("base").position_start() + 1
        self._pitch = plant.GetPositionNames(add_model_instance_prefix=False).index("base_qz")
        # A discrete plant's positions lead its one state group ([q, v]): read entries there
        # (GetPositions copies q every call); a continuous plant's through GetPositions.
        self._discrete = plant.num_discrete_state_groups() == 1
        self._sensor = built.diagram.GetSubsystemByName("foot_wrench_sensor")
        self._other_contacts = self._sensor.GetOutputPort("other_contacts")  # (by name: 1.6 us)
        self._root = None  # the root context whose subsystem contexts are these (each call's)
        self._plant_context = self._sensor_context = None
        self._threshold = built.scenario.metrics.fall_hip_height
        if push is not None:
            self._injector = built.diagram.GetSubsystemByName("push_injector")
            step_output = task_entry(built.scenario.task).step_output
            self._count_index = None  # the step count's entry in the controller's one group
            if step_output is not None:
                port, index = step_output
                self._count_index = built.controller.block(port).start + index
            self._count, self._last, self._done_at = None, push.last_rise, None
            self._injector_context = self._controller_context = None

    def _stop(self, reason: str) -> EventStatus:
        # drake 1.58 requires the system that stops the run (1.51 also took None).
        return EventStatus.ReachedTermination(self.built.diagram, reason)

    def _fall_stop(self, t: float, reason: str) -> EventStatus:
        return self._fell(t, reason, f"fall at t = {t:.3f} s: {reason}")

    def _fell(self, t: float, reason: str, message: str | None = None) -> EventStatus:
        self.fall = {"time": t, "reason": reason}
        return self._stop(reason if message is None else message)

    def __call__(self, root_context) -> EventStatus:
        # (Called after every plant step: each pybind call here is a microsecond a step.)
        if root_context is not self._root:  # (the same root every step: looked up once)
            self._root = root_context
            self._plant_context = self._plant.GetMyContextFromRoot(root_context)
            self._sensor_context = self._sensor.GetMyContextFromRoot(root_context)
            if self.push is not None:
                self._injector_context = self._injector.GetMyContextFromRoot(root_context)
                self._controller_context = self.built.controller.GetMyContextFromRoot(root_context)
        if self.fall is not None:  # (a run advanced again after its fall stops again)
            return self._stop(f"fall at t = {root_context.get_time():.3f} s: {self.fall['reason']}")
        if self._discrete:
            q = self._plant_context.get_discrete_state_vector()  # (indexed as q: [q, v])
        else:
            q = self._plant.GetPositions(self._plant_context)
        hip_z = q[self._base_z]
        if hip_z < self._threshold:
            reason = f"hip height {hip_z:.3f} m below {self._threshold} m"
            return self._fall_stop(root_context.get_time(), reason)
        others = self._other_contacts.Eval(self._sensor_context)[0]
        if others > 0:
            reason = f"{int(others)} contact(s) on bodies other than the soles"
            return self._fall_stop(root_context.get_time(), reason)
        if self.push is not None:
            status = self._pushed(root_context.get_time(), q)
            if status is not None:
                return status
        if self.progress and root_context.get_time() >= self._next_report:
            t, wall = root_context.get_time(), time.perf_counter() - self._start
            print(f"  t = {t:5.1f} / {self.duration:.1f} s  (wall {wall:5.1f} s)", file=sys.stderr)
            self._next_report += PROGRESS_EVERY
        return _SUCCEEDED

    def _steps_counted(self) -> int:
        state = self._controller_context.get_discrete_state_vector()  # (its one group)
        return int(round(state[self._count_index]))

    def _pushed(self, t: float, q) -> EventStatus | None:
        """The push rules' verdict at time t (None: go on)."""
        rules = self.push
        if rules.until_step:
            self.reached = self._steps_counted() >= rules.step
            return self._stop("the checkpoint's step") if self.reached else None
        start = self._injector.start_time(self._injector_context)
        # A phase trigger's start is NaN until it fires; a time trigger's is its time from t = 0.
        started = not math.isnan(start) and t >= start
        if started and abs(q[self._pitch]) > rules.fall_torso_angle:
            return self._fell(t, f"torso pitch beyond {rules.fall_torso_angle} rad")
        if self._count_index is None:
            return None
        count = self._steps_counted()
        if self._count is None:  # the run's start (a checkpoint's rise: last_rise)
            self._count = count
        if count > self._count:
            self._count = count
            if started and t - self._last >= rules.min_step_time:
                self.touchdowns += 1
            self._last = t
        if not started and count > rules.step:
            self.unpushed = True
            return self._stop("the pushed step ended without the push")
        if self._done_at is None and self.touchdowns >= rules.touchdowns:
            self._done_at = t
        if self._done_at is not None:
            if t >= self._done_at + rules.settle_time - 0.5 * self.built.scenario.controller.period:
                self.done = True
                return self._stop("the run's end")
        elif started and t > start + rules.stall_time:
            return self._fell(t, f"not {rules.touchdowns} steps within {rules.stall_time} s")
        return None


def _meshcat_visualizers(built: BuiltDiagram) -> list[MeshcatVisualizer]:
    return [s for s in built.diagram.GetSystems() if isinstance(s, MeshcatVisualizer)]


def save_diagram_picture(built: BuiltDiagram, output_dir: Path) -> None:
    dot = built.diagram.GetGraphvizString(max_depth=1)
    (output_dir / "diagram.dot").write_text(dot)
    save_diagram_png(built.diagram, output_dir / "diagram.png")
    if shutil.which("dot"):
        subprocess.run(
            ["dot", "-Tsvg", "-o", str(output_dir / "diagram.svg")], input=dot.encode(), check=False
        )


def simulate(
    scenario: Scenario,
    visualize: Visualize = "none",
    meshcat: Meshcat | None = None,
    progress: bool = True,
) -> Simulation:
    """Builds the scenario's diagram and simulates `scenario.duration` s (or up to a fall)."""
    built = build_diagram(scenario, visualize=visualize, meshcat=meshcat)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    monitor = RunMonitor(built, scenario.duration, progress)
    simulator.set_monitor(monitor)
    recorders = _meshcat_visualizers(built)
    if meshcat is not None:
        # A side view of the sagittal plane, framing the walk (or the stance).
        x_end = built.schedule.final_midpoint if built.schedule is not None else 0.0
        x_mid = 0.5 * (built.initial_positions[0] + x_end)
        meshcat.SetCameraPose([x_mid, -2.2 - 0.8 * abs(x_end), 0.8], [x_mid, 0.0, 0.45])
    for visualizer in recorders:
        visualizer.StartRecording(set_transforms_while_recording=True)

    wall_start = time.perf_counter()
    simulator.Initialize()
    end_time = scenario.simulator_config.start_time + scenario.duration
    simulator.AdvanceTo(end_time)
    wall_time = time.perf_counter() - wall_start
    sim_time = context.get_time()

    for visualizer in recorders:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    html = meshcat.StaticHtml() if recorders and meshcat is not None else None
    log = collect_log(
        built.loggers,
        context,
        built.plant,
        scenario.model,
        built.controller.task.tracked,
        built.from_state_log,
    )
    run = {
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "fell": monitor.fall is not None,
        "fall": monitor.fall,
        "stopped_early": sim_time < end_time - 1e-9,
    }
    return Simulation(built, log, run, html)


def save_record(
    scenario: Scenario, simulation: Simulation, output_dir: Path, save_figures: bool = True
) -> dict:
    """Writes the record of a simulation into `output_dir` (log.npz, summary.json, the diagram,
    meshcat.html, the figures) and returns the summary."""
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    save_diagram_picture(simulation.built, output_dir)
    if simulation.meshcat_html is not None:
        (output_dir / "meshcat.html").write_text(simulation.meshcat_html)
    log = simulation.log
    log.save(output_dir / "log.npz")
    geometry = run_geometry(scenario)
    found, kinematics = judge(log, geometry)
    summary = summarize(scenario, log, simulation.run, found)
    write_summary(output_dir / "summary.json", summary)
    if save_figures:
        figures.save_all(scenario, log, output_dir, geometry, kinematics)
    return summary


def run_scenario(
    scenario: Scenario,
    output_dir: Path,
    visualize: Visualize = "none",
    meshcat: Meshcat | None = None,
    progress: bool = True,
    save_figures: bool = True,
) -> RunResult:
    """Simulates `scenario` and writes its record into `output_dir`."""
    simulation = simulate(scenario, visualize, meshcat, progress)
    summary = save_record(scenario, simulation, output_dir, save_figures)
    return RunResult(Path(output_dir), simulation.log, summary, simulation.built)
