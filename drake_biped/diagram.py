"""One diagram builder: a scenario in, the whole diagram out.

    plant + scene graph  <-  controller (QpController + the scenario's task; the task's own
                             systems, e.g. the separate LIPM-MPC planner: tasks/registry.py)
                             <-  state (through sensor_faults when the scenario's faults
                                 touch the measured state)
    push injector -> plant.applied_spatial_force (its push_request input exported on demand;
                     a phase trigger reads the task's phase and its step count)
    foot wrench sensor, loggers, visualization

Every subsystem is added by name and wired by port name; the diagram exports `robot_state`,
`actuation` and `foot_wrench` for tests (its moments NaN when the scenario's `logging.signals`
leave foot_wrench out: FootWrenchSensor's `moments`).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Literal

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.lcm import DrakeLcm
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink
from pydrake.visualization import ApplyVisualizationConfig

from drake_biped.analysis.metrics import SupportGeometry
from drake_biped.fault_injection import controller_robot, solve_faults
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.plant import SOLE_FRAMES, add_simulation_plant, robot_indices, sole_extent
from drake_biped.pose import standing_pose
from drake_biped.scenario import OnDemand, Scenario, ScenarioError
from drake_biped.systems.com_sensor import CenterOfMassSensor
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor
from drake_biped.systems.lipm_mpc_planner import LipmMpcPlanner
from drake_biped.systems.plan_log import PlanLog, ReferenceLog
from drake_biped.systems.push_injector import PushInjector
from drake_biped.systems.qp_controller import QpController
from drake_biped.systems.sensor_faults import has_sensor_faults, make_sensor_faults
from drake_biped.tasks.registry import TaskContext, Wiring, task_entry

Visualize = Literal["meshcat", "meldis", "none"]
VISUALIZE_CHOICES = ("meshcat", "meldis", "none")


@dataclasses.dataclass
class BuiltDiagram:
    diagram: Diagram
    plant: MultibodyPlant
    controller: QpController
    loggers: dict[str, VectorLogSink | ReferenceLog]  # FindLog(context) each (plan_log.py)
    scenario: Scenario
    initial_positions: np.ndarray
    support: SupportGeometry
    schedule: GaitSchedule | None = None
    planner: LipmMpcPlanner | None = None
    meshcat: Meshcat | None = None
    lcm: DrakeLcm | None = None  # owned here: the diagram's LCM systems point to it
    initial_velocities: np.ndarray | None = None  # None: at rest
    # The logged signals of FROM_STATE_LOG the record computes after the run (collect_log).
    from_state_log: tuple[str, ...] = ()

    def set_initial_state(self, context: Context) -> None:
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        self.plant.SetPositions(plant_context, self.initial_positions)
        v0 = self.initial_velocities
        self.plant.SetVelocities(
            plant_context, np.zeros(self.plant.num_velocities()) if v0 is None else v0
        )


def initial_pose(plant: MultibodyPlant, scenario: Scenario) -> np.ndarray:
    pose = scenario.initial_pose
    return standing_pose(plant, pose.hip_height, pose.com_ahead_of_ankle, pose.ankle_x)


def make_schedule(plant: MultibodyPlant, q0: np.ndarray, gait: GaitConfig) -> GaitSchedule:
    """The walk of `gait` from the soles' positions in the initial pose."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    x = {
        leg: plant.GetFrameByName(frame).CalcPoseInWorld(context).translation()[0]
        for leg, frame in SOLE_FRAMES.items()
    }
    return GaitSchedule(gait, x["left"], x["right"])


# Signals whose port is not logged in the loop (a Python call every tick) but computed from the
# state log after the run, to the same bits (records.collect_log): the COM (com_sensor.com_states).
FROM_STATE_LOG = ("com",)


def _logged(signals: list[str] | None, sources: dict) -> list[str]:
    """The names of the scenario's `logging.signals` (None: all of `sources`), in order."""
    if signals is None:
        return list(sources)
    unknown = [name for name in signals if name not in sources]
    if unknown:
        raise ScenarioError(
            f"logging.signals: {', '.join(unknown)} not among this scenario's signals "
            f"({', '.join(sources)})"
        )
    return list(dict.fromkeys(signals))


def build_diagram(
    scenario: Scenario,
    visualize: Visualize = "none",
    meshcat: Meshcat | None = None,
    lcm: DrakeLcm | None = None,
) -> BuiltDiagram:
    """Builds the diagram of `scenario` (never mutated).

    Args:
        scenario: the loaded scenario.
        visualize: "meshcat" (needs `meshcat`), "meldis" (LCM for
            `python -m pydrake.visualization.meldis`) or "none".
        meshcat: the Meshcat instance for "meshcat".
        lcm: the LCM bus for "meldis" (default: the default URL); tests pass memq://.
    """
    if visualize not in VISUALIZE_CHOICES:
        raise ValueError(f"visualize must be one of {VISUALIZE_CHOICES}, got {visualize!r}")
    if visualize == "meshcat" and meshcat is None:
        raise ValueError("visualize='meshcat' needs a Meshcat instance")
    builder = DiagramBuilder()
    faults = scenario.faults
    plant, scene_graph, _ = add_simulation_plant(
        builder, scenario.model, scenario.plant_config, faults.ground_friction
    )

    q0, v0 = initial_pose(plant, scenario), None
    entry = task_entry(scenario.task)
    if entry.initial_state is not None:  # the task's own start (a gait's periodic orbit)
        x0 = entry.initial_state(scenario.task, scenario, plant)
        q0, v0 = x0[: plant.num_positions()], x0[plant.num_positions() :]
    schedule = make_schedule(plant, q0, scenario.task.gait) if entry.walks else None
    task_context = TaskContext(scenario, plant, q0, schedule)
    cfg = scenario.controller
    task = entry.make(scenario.task, task_context)
    controller = builder.AddNamedSystem(
        "controller",
        QpController(
            scenario.model,
            task,
            cfg.qp,
            cfg.period,
            robot=controller_robot(scenario.model, faults),
            solve_fault=solve_faults(faults, cfg.period),
        ),
    )
    state_port = plant.get_state_output_port()
    measured_port = state_port  # what the controller reads: the state, or its faulty reading
    if has_sensor_faults(faults):
        sensor_faults = builder.AddNamedSystem(
            "sensor_faults", make_sensor_faults(faults, robot_indices(plant), cfg.period)
        )
        builder.Connect(state_port, sensor_faults.GetInputPort("robot_state"))
        measured_port = sensor_faults.GetOutputPort("measured_state")
    builder.Connect(measured_port, controller.GetInputPort("robot_state"))
    # Its outputs: its one state group split in C++ (QpController.output_ports).
    outputs = controller.output_ports(builder)
    builder.Connect(outputs["actuation"], plant.get_actuation_input_port())
    # The planner's COM: the controller's model at the state it reads (a robot has no other).
    robot = controller.robot
    com_sensor = builder.AddNamedSystem(
        "com_sensor", CenterOfMassSensor(robot.plant, robot.context)
    )
    builder.Connect(measured_port, com_sensor.GetInputPort("robot_state"))
    systems, task_sources = entry.wire(
        scenario.task, Wiring(builder, controller, com_sensor, task_context)
    )

    push = scenario.push
    injector = None
    if push.force != 0.0 or isinstance(push.trigger, OnDemand):
        phase = entry.phase_output
        injector = builder.AddNamedSystem(
            "push_injector",
            PushInjector(plant, push.force, push.trigger, push.duration, push.height, cfg.period),
        )
        builder.Connect(
            injector.GetOutputPort("applied_spatial_force"),
            plant.get_applied_spatial_force_input_port(),
        )
        if phase is not None and injector.HasInputPort("phase"):
            builder.Connect(outputs[phase], injector.GetInputPort("phase"))
        if entry.step_output is not None and injector.HasInputPort("step"):
            port, index = entry.step_output  # one entry of a task port: a 1-row selector
            source = outputs[port]
            select = np.zeros((1, source.size()))
            select[0, index] = 1.0
            selector = builder.AddNamedSystem("push_step", MatrixGain(select))
            builder.Connect(source, selector.get_input_port())
            builder.Connect(selector.get_output_port(), injector.GetInputPort("step"))

    # The moments My only where the record logs the wrench (the controllers read Fz alone).
    moments = scenario.logging.signals is None or "foot_wrench" in scenario.logging.signals
    sensor = builder.AddNamedSystem(
        "foot_wrench_sensor", FootWrenchSensor(plant, cfg.period, moments=moments)
    )
    builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
    builder.Connect(state_port, sensor.GetInputPort("robot_state"))
    if controller.HasInputPort("foot_wrench"):
        builder.Connect(sensor.GetOutputPort("foot_wrench"), controller.GetInputPort("foot_wrench"))

    period = scenario.controller.period
    sources = {
        "state": state_port,
        "actuation": outputs["actuation"],
        "diagnostics": outputs["diagnostics"],
        "foot_wrench": sensor.GetOutputPort("foot_wrench"),
        "other_contacts": sensor.GetOutputPort("other_contacts"),
        "output_tracking": outputs["output_tracking"],
        "com": com_sensor.GetOutputPort("com"),
    }
    if injector is not None:  # the force applied now, in every pushed run's log
        sources["push_force"] = injector.GetOutputPort("push_force")
    # The task's own outputs (the unified QP's LIPM references) and its systems' (the planner's).
    for name, _ in task.outputs:
        sources[name] = outputs[name]
    sources.update(task_sources)
    loggers = {}
    logged = _logged(scenario.logging.signals, sources)
    from_state_log = tuple(name for name in logged if name in FROM_STATE_LOG)
    # The planner's references: computed after the run from its plan's log, at the state
    # log's times (systems/plan_log.py).
    from_plan_log = [name for name in logged if isinstance(sources[name], PlanLog)]
    for name in logged:
        if name in from_state_log or name in from_plan_log:
            if "state" not in logged:
                source = "state log" if name in from_state_log else "plan log, at the state's times"
                raise ScenarioError(f"logging.signals: {name} comes from the {source}: add state")
            continue
        logger = LogVectorOutput(sources[name], builder, scenario.logging.period or period)
        logger.set_name(f"{name}_logger")
        loggers[name] = logger
    for name in from_plan_log:  # (stand-ins: FindLog computes the log, in the loggers' order)
        loggers[name] = sources[name].logger(builder, name, loggers["state"])
    loggers = {name: loggers[name] for name in logged if name in loggers}

    # The diagram keeps a raw pointer to the LCM bus: BuiltDiagram holds it for as long.
    if visualize == "meshcat":
        lcm = DrakeLcm("memq://")  # the LCM publishers go nowhere: Meshcat only
        ApplyVisualizationConfig(scenario.visualization, builder, meshcat=meshcat, lcm=lcm)
    elif visualize == "meldis":
        config = copy.deepcopy(scenario.visualization)  # never mutate the scenario
        config.enable_meshcat_creation = False
        lcm = lcm or DrakeLcm()
        ApplyVisualizationConfig(config, builder, lcm=lcm)

    builder.ExportOutput(state_port, "robot_state")
    builder.ExportOutput(outputs["actuation"], "actuation")
    builder.ExportOutput(sensor.GetOutputPort("foot_wrench"), "foot_wrench")
    if injector is not None and injector.HasInputPort("push_request"):
        builder.ExportInput(injector.GetInputPort("push_request"), "push_request")
    diagram = builder.Build()
    diagram.set_name(f"drake_biped_{scenario.name}")

    return BuiltDiagram(
        diagram=diagram,
        plant=plant,
        controller=controller,
        loggers=loggers,
        scenario=scenario,
        initial_positions=q0,
        initial_velocities=v0,
        from_state_log=from_state_log,
        support=SupportGeometry(*sole_extent(plant, scene_graph)),
        schedule=schedule,
        planner=systems.get("planner"),
        meshcat=meshcat if visualize == "meshcat" else None,
        lcm=lcm,
    )
