"""The live session: a scenario's walk in real time in Meshcat, driven by the controls.

The loop advances the Simulator (target real-time rate 1, or the user's) in short slices and,
between them, reads the controls, hands queued pushes to the injector and redraws the
telemetry. Reset (or a controller pick) saves the run so far and starts the walk again on a
freshly built diagram; the end (Ctrl-C, the `duration` limit) saves the last run. A record is
the one of `run.save_record` (log, summary, figures, meshcat.html), with the pushes the user
gave: the logged `push_force` (the injector's output, every tick) and `live_pushes`
([time requested s, force N, duration s] per click), also in summary.json.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

from pydrake.geometry import Meshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_biped.analysis.records import collect_log, write_summary
from drake_biped.diagram import build_diagram
from drake_biped.live.controls import (
    ControlEvents,
    LiveControls,
    PushRequests,
    controller_choices,
    default_push,
    live_scenario,
)
from drake_biped.live.telemetry import Telemetry
from drake_biped.run import RunMonitor, Simulation, _meshcat_visualizers, save_record
from drake_biped.scenario import Scenario

SLICE = 0.02  # [s] of simulated time between looks at the controls
DRAW_EVERY = 0.1  # [s] of wall time between telemetry redraws
RATE_WINDOW = 2.0  # [s] of wall time over which the achieved real-time rate is measured
ENDLESS = 1e6  # [s]: the live walk runs until stopped (then stands at the walk's end)


@dataclasses.dataclass
class LiveOptions:
    output_dir: Path
    duration: float | None = None  # [s] simulated time of one run; None: until Ctrl-C
    realtime_rate: float = 1.0
    start_paused: bool = False  # wait for "Pause / resume" before the walk starts
    force: float | None = None  # [N]; None: default_push
    push_duration: float | None = None  # [s]


class _Run:
    """One run (from start or a reset): its diagram, simulator and pushes."""

    def __init__(self, scenario: Scenario, meshcat: Meshcat, realtime_rate: float):
        self.scenario = scenario
        self.built = build_diagram(scenario, visualize="meshcat", meshcat=meshcat)
        self.simulator = Simulator(self.built.diagram)
        ApplySimulatorConfig(scenario.simulator_config, self.simulator)
        self.simulator.set_target_realtime_rate(realtime_rate)
        self.context = self.simulator.get_mutable_context()
        self.built.set_initial_state(self.context)
        injector = self.built.diagram.GetSubsystemByName("push_injector")
        self.pushes = PushRequests(self.built.diagram, injector)
        self.pushes.attach(self.context)
        self.monitor = RunMonitor(self.built, scenario.duration, progress=False)
        self.simulator.set_monitor(self.monitor)
        self.visualizers = _meshcat_visualizers(self.built)
        # The side view simulate() takes (run.py), framing the walk.
        schedule = self.built.schedule
        x_end = schedule.final_midpoint if schedule is not None else 0.0
        x_mid = 0.5 * (self.built.initial_positions[0] + x_end)
        meshcat.SetCameraPose([x_mid, -2.2 - 0.8 * abs(x_end), 0.8], [x_mid, 0.0, 0.45])
        meshcat.DeleteRecording()
        for visualizer in self.visualizers:
            visualizer.StartRecording(set_transforms_while_recording=True)
        self.simulator.Initialize()
        self.wall_time = 0.0  # [s] spent simulating (pauses excluded)

    @property
    def fall(self) -> dict | None:
        return self.monitor.fall

    def advance(self, until: float) -> None:
        start = time.perf_counter()
        self.simulator.AdvanceTo(until)
        self.wall_time += time.perf_counter() - start

    def save(self, output_dir: Path, meshcat: Meshcat, controller: str, end: float) -> dict:
        for visualizer in self.visualizers:
            visualizer.StopRecording()
            visualizer.PublishRecording()
        built, context = self.built, self.context
        log = collect_log(
            built.loggers, context, built.plant, self.scenario.model, built.controller.task.tracked
        )
        log.extra["live_pushes"] = self.pushes.log_array()
        sim_time = context.get_time()
        run = {
            "sim_time_s": sim_time,
            "wall_time_s": self.wall_time,
            "fell": self.fall is not None,
            "fall": self.fall,
            "stopped_early": sim_time < end - 1e-9,
        }
        simulation = Simulation(built, log, run, meshcat.StaticHtml())
        summary = save_record(self.scenario, simulation, output_dir)
        summary["live"] = {
            "controller": controller,
            "pushes": [
                {"time_requested_s": t, "force_n": f, "duration_s": d}
                for t, f, d in self.pushes.given
            ],
        }
        write_summary(Path(output_dir) / "summary.json", summary)
        return summary


def run_live(scenario: Scenario, meshcat: Meshcat, options: LiveOptions) -> list[Path]:
    """Runs the live session until Ctrl-C (or `options.duration` of simulated time); returns
    the folders of the saved records (the last run in `output_dir`, earlier ones, ended by
    Reset, in `output_dir/previous/N`)."""
    scenario = dataclasses.replace(scenario, duration=options.duration or ENDLESS)
    probe = build_diagram(scenario)  # the model's mass, for the default push
    mass = probe.plant.CalcTotalMass(probe.plant.CreateDefaultContext())
    force, duration = default_push(mass)
    force = options.force if options.force is not None else force
    duration = options.push_duration if options.push_duration is not None else duration
    choices = controller_choices(live_scenario(scenario, force, duration))
    # The scenario's own controller first.
    controller = next(k for k, c in choices.items() if type(c.task) is type(scenario.task))
    controls = LiveControls(meshcat, force, duration, list(choices))
    print(f"live: Meshcat at {meshcat.web_url()}", flush=True)
    print(f"live: {scenario.name}, {mass:.3f} kg, push {force:.1f} N x {duration} s", flush=True)

    saved: list[Path] = []
    run = _Run(choices[controller], meshcat, options.realtime_rate)
    telemetry = Telemetry(meshcat, run.built)
    end = scenario.duration
    paused, rate, last_draw = options.start_paused, 0.0, 0.0
    window_start, window_sim = time.perf_counter(), 0.0

    def save_run(folder: Path) -> None:
        print(f"live: saving the run to {folder}", flush=True)
        run.save(folder, meshcat, controller, end)
        saved.append(folder)

    try:
        while True:
            events: ControlEvents = controls.poll()
            if events.reset or events.controller is not None:
                save_run(options.output_dir / "previous" / str(len(saved) + 1))
                controller = events.controller or controller
                telemetry.close()
                run = _Run(choices[controller], meshcat, options.realtime_rate)
                telemetry = Telemetry(meshcat, run.built)
                paused, window_start, window_sim = False, time.perf_counter(), 0.0
            if events.pause_toggles % 2:
                paused = not paused
                if not paused:  # the real-time pacing restarts from now
                    run.simulator.ResetStatistics()
                    window_start, window_sim = time.perf_counter(), run.context.get_time()
            force_now, duration_now = controls.push_setting()
            for sign in events.pushes:
                run.pushes.request(sign * force_now, duration_now)
                t = run.context.get_time()
                print(f"live: push {sign * force_now:+.1f} N x {duration_now} s at t = {t:.3f} s")
            t = run.context.get_time()
            running = not paused and run.fall is None and t < end - 1e-9
            if running:
                run.pushes.update(run.context)
                run.advance(min(t + SLICE, end))
            else:
                time.sleep(SLICE)
            now = time.perf_counter()
            if now - window_start >= RATE_WINDOW and running:
                rate = (run.context.get_time() - window_sim) / (now - window_start)
                window_start, window_sim = now, run.context.get_time()
            if now - last_draw >= DRAW_EVERY or not running:
                note = f"{run.pushes.pending()} push(es) queued" if run.pushes.pending() else ""
                telemetry.update(run.context, rate, run.fall, paused, note)
                last_draw = now
            if options.duration is not None and (
                run.context.get_time() >= end - 1e-9 or run.fall is not None
            ):
                break
    except KeyboardInterrupt:
        print("live: stopped (Ctrl-C)", file=sys.stderr, flush=True)
    save_run(options.output_dir)
    telemetry.close()
    controls.close()
    return saved
