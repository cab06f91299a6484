"""Runs a scenario: `simulate` builds and simulates (progress, fall detection) and returns the
log; `save_record` writes the record, judges it (judge.py) and plots it (figures.py) from the
log and the scenario; `run_scenario` does both."""

from __future__ import annotations

import dataclasses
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

PROGRESS_EVERY = 1.0  # [s] of simulated time between progress lines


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


class _Monitor:
    """Stops the simulation on a fall and prints progress on long runs."""

    def __init__(self, built: BuiltDiagram, duration: float, progress: bool):
        self.built, self.duration, self.progress = built, duration, progress
        self.fall: dict | None = None
        self._next_report = PROGRESS_EVERY
        self._start = time.perf_counter()
        plant = built.plant
        self._base_z = plant.GetJointByName("base").position_start() + 1
        self._sensor = built.diagram.GetSubsystemByName("foot_wrench_sensor")
        self._threshold = built.scenario.metrics.fall_hip_height

    def __call__(self, root_context) -> EventStatus:
        t = root_context.get_time()
        plant_context = self.built.plant.GetMyContextFromRoot(root_context)
        hip_z = self.built.plant.GetPositions(plant_context)[self._base_z]
        reason = None
        if hip_z < self._threshold:
            reason = f"hip height {hip_z:.3f} m below {self._threshold} m"
        else:
            sensor_context = self._sensor.GetMyContextFromRoot(root_context)
            others = self._sensor.GetOutputPort("other_contacts").Eval(sensor_context)[0]
            if others > 0:
                reason = f"{int(others)} contact(s) on bodies other than the soles"
        if reason is not None:
            self.fall = {"time": t, "reason": reason}
            # drake 1.58 requires the system that stops the run (1.51 also took None).
            message = f"fall at t = {t:.3f} s: {reason}"
            return EventStatus.ReachedTermination(self.built.diagram, message)
        if self.progress and t >= self._next_report:
            wall = time.perf_counter() - self._start
            print(f"  t = {t:5.1f} / {self.duration:.1f} s  (wall {wall:5.1f} s)", file=sys.stderr)
            self._next_report += PROGRESS_EVERY
        return EventStatus.Succeeded()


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
    monitor = _Monitor(built, scenario.duration, progress)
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
        built.loggers, context, built.plant, scenario.model, built.controller.task.tracked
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
