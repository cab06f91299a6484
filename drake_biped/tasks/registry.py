"""The one place that says what each task variant of a scenario builds and wires.

Like Drake's hardware_sim (`ApplyDriverConfigs` over the tagged `!IiwaDriver` variants), a
scenario's `task:` is a tagged variant (scenario.py); `TASKS` maps each variant to how it is
checked, which Task it makes, which systems it adds beside the controller (the separate
planner) and where its phase is for a push triggered by phase. The diagram builder wires the
rest generically from the task's declared ports (foot_wrench, extra outputs).

Adding a task: its module in tasks/ (the Task and its scenario variant, a dataclass), one entry
here (the scenario's `TaskConfig` union is built from this table), a scenario that uses it.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Callable

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from drake_biped.control.contact_mode import ContactSwitchConfig
from drake_biped.control.unified_qp import SYNTHESIS_ZMP
from drake_biped.planning.gait import GaitSchedule
from drake_biped.planning.lipm_mpc import LipmMpc
from drake_biped.planning.lipm_mpc_problem import MpcConfig
from drake_biped.systems.lipm_mpc_planner import (
    ComVelocityFilter,
    LipmMpcPlanner,
    plan_output,
    reference_outputs,
)
from drake_biped.systems.plan_log import PlanLog
from drake_biped.tasks.base import Task
from drake_biped.tasks.human_walking import (
    WALKING_STATE,
    HumanWalking,
    make_human_walking,
    orbit_start,
)
from drake_biped.tasks.stand import Stand, StandTask
from drake_biped.tasks.unified_zmp import UnifiedZmpTask, UnifiedZmpWalking
from drake_biped.tasks.zmp_tracking import PlannerConfig, ZmpTrackingTask, ZmpWalking


@dataclasses.dataclass
class TaskContext:
    """What a task's builder may use: the simulation plant, the initial pose, the walk."""

    scenario: object  # scenario.Scenario
    plant: MultibodyPlant
    q0: np.ndarray
    schedule: GaitSchedule | None


@dataclasses.dataclass
class Wiring:
    """What a task's wiring may connect to (all added by name to `builder`)."""

    builder: DiagramBuilder
    controller: object  # the QpController
    com_sensor: object  # CenterOfMassSensor
    context: TaskContext


@dataclasses.dataclass(frozen=True)
class TaskEntry:
    """How one task variant is checked, made and wired.

    Attributes:
        make: the Task of a scenario.
        walks: whether it walks a gait schedule (the variant then has a `gait` field, which the
            builder makes the schedule of).
        check: raises ValueError naming the field that is wrong or does not apply.
        wire: adds systems beside the controller; returns (systems by name, logged output
            ports by log name; a PlanLog for a signal the record computes after the run).
        phase_output: the controller's output port carrying the task's phase tau (for a push
            triggered by phase), or None.
        step_output: (the controller's output port, index) of the task's step count (for a
            phase-triggered push on a chosen step, scenario.AtPhase `step`), or None.
        initial_state: the run's initial state x = (q, v) of (task, scenario, plant), or None
            for the scenario's standing pose at rest.
        judged_outputs: the task's logged outputs a push-robustness run is also judged by
            (analysis/sweep.py: the peak centroidal momentum after the push).
    """

    make: Callable[[object, TaskContext], Task]
    walks: bool = False
    check: Callable[[object, object], None] = lambda task, scenario: None
    wire: Callable[[object, Wiring], tuple[dict, dict]] = lambda task, wiring: ({}, {})
    phase_output: str | None = None
    step_output: tuple[str, int] | None = None
    initial_state: Callable[[object, object, MultibodyPlant], np.ndarray] | None = None
    judged_outputs: tuple[str, ...] = ()


def com_height(plant: MultibodyPlant, q0: np.ndarray) -> float:
    """The robot's COM height in the initial pose [m] (the LIPM's z0)."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    return float(plant.CalcCenterOfMassPositionInWorld(context)[2])


def mpc_config(lipm, ctx: TaskContext, solver: str | None = None) -> MpcConfig:
    """The LIPM-MPC's parameters of a task's `planner`/`mpc` section for this robot."""
    return lipm.mpc_config(com_height(ctx.plant, ctx.q0), solver)


def _check_lipm(lipm, gait, section: str, scenario) -> None:
    """The MPC's settings (checked by building its config) and one rule across sections: the
    MPC plans the ZMP inside bounds the CLF-QP also allows."""
    try:
        lipm.mpc_config(com_height=0.6)  # any plausible z0: the robot's is unknown yet
    except ValueError as e:
        raise ValueError(f"{section}: {e}") from e
    qp = scenario.controller.qp
    back = gait.zmp_back if qp.zmp_back is None else qp.zmp_back  # None: the gait's
    front = gait.zmp_front if qp.zmp_front is None else qp.zmp_front
    if gait.zmp_back < back or gait.zmp_front > front:
        raise ValueError(
            f"the MPC's ZMP bounds task.gait.zmp_back/zmp_front ({gait.zmp_back}, "
            f"{gait.zmp_front}) must lie within the CLF-QP's controller.qp.zmp_back/zmp_front "
            f"({back}, {front})"
        )


def _check_zmp_walking(task: ZmpWalking, scenario) -> None:
    _check_lipm(task.planner, task.gait, "task.planner", scenario)
    if not task.planner.replan_period > 0:
        raise ValueError("task.planner.replan_period must be positive")
    _velocity_filter(task.planner, scenario.controller.period)


def _velocity_filter(planner: PlannerConfig, tick: float) -> ComVelocityFilter | None:
    """The planner's COM velocity filter of the scenario's fields (None: off, its period then
    unused and unchecked), ticking with the controller unless given its own period. The filter
    checks its fields itself (ComVelocityFilter.__post_init__); its message is given the
    scenario's field names."""
    if planner.com_velocity_time_constant is None:
        return None
    period = tick if planner.com_velocity_period is None else planner.com_velocity_period
    try:
        return ComVelocityFilter(
            period, planner.com_velocity_time_constant, planner.com_velocity_predict
        )
    except ValueError as e:  # ComVelocityFilter.period -> task.planner.com_velocity_period
        raise ValueError(str(e).replace("ComVelocityFilter.", "task.planner.com_velocity_")) from e


def _check_unified(task: UnifiedZmpWalking, scenario) -> None:
    _check_lipm(task.mpc, task.gait, "task.mpc", scenario)
    if task.synthesis_zmp not in SYNTHESIS_ZMP:
        raise ValueError(
            f"task.synthesis_zmp {task.synthesis_zmp!r} is not one of {', '.join(SYNTHESIS_ZMP)}"
        )
    if task.capture_penalty is not None and not task.capture_penalty > 0:
        raise ValueError(f"task.capture_penalty must be positive [1/m], got {task.capture_penalty}")
    if task.mpc_on_grid and task.mpc.cost != "eq36":
        raise ValueError(
            f"task.mpc_on_grid needs task.mpc.cost 'eq36' (the source cost's H is dense in the"
            f" ZMP samples), got {task.mpc.cost!r}"
        )
    first = task.mpc_grid_min_first
    if first is not None:
        if not task.mpc_on_grid:
            raise ValueError(
                "task.mpc_grid_min_first is the on-grid first sample's shortest duration: it"
                " needs task.mpc_on_grid: true"
            )
        if not 0.0 <= first < task.mpc.dt:
            raise ValueError(
                f"task.mpc_grid_min_first must be in [0, task.mpc.dt) = [0, {task.mpc.dt}) [s],"
                f" got {first}"
            )


def _wire_planner(task: ZmpWalking, wiring: Wiring) -> tuple[dict, dict]:
    """The separate LIPM-MPC: COM sensor -> planner -> controller.plan (C++ state outputs: no
    Python call a step), its references logged as a PlanLog (computed after the run from the
    plan logged at the re-plans, systems/plan_log.py). With the COM velocity filter, which
    evaluates the references every filter step, the tick shares them (controller.com_reference);
    a planner without the plan's ports (an older version's) is wired and logged by its
    references, as it was."""
    ctx, builder = wiring.context, wiring.builder
    mpc = LipmMpc(mpc_config(task.planner, ctx), ctx.schedule)
    velocity_filter = _velocity_filter(task.planner, ctx.scenario.controller.period)
    options = {}  # off: the planner's construction as before (tests/test_loop_identity.py)
    if velocity_filter is not None:
        options["velocity_filter"] = velocity_filter
    planner = builder.AddNamedSystem(
        "planner", LipmMpcPlanner(mpc, replan_period=task.planner.replan_period, **options)
    )
    builder.Connect(
        wiring.com_sensor.GetOutputPort("com_x_state"), planner.GetInputPort("com_state")
    )
    plan = plan_output(builder, planner)  # C++: the tick computes com_reference from it
    if plan is None or velocity_filter is not None:
        references = reference_outputs(builder, planner)  # one Python output, split in C++
        builder.Connect(
            references["com_reference"], wiring.controller.GetInputPort("com_reference")
        )
    else:
        builder.Connect(plan, wiring.controller.GetInputPort("plan"))
    if plan is None:
        logged = {name: references[name] for name in ("zmp_reference", "com_reference")}
    else:
        plan_log = PlanLog(planner, plan)
        logged = {"zmp_reference": plan_log, "com_reference": plan_log}
    logged["mpc_failures"] = planner.GetOutputPort("num_failures")
    return {"planner": planner}, logged


TASKS: dict[type, TaskEntry] = {
    Stand: TaskEntry(make=lambda task, ctx: StandTask()),
    ZmpWalking: TaskEntry(
        make=lambda task, ctx: ZmpTrackingTask(
            ctx.schedule, task.switching, mpc_config(task.planner, ctx)
        ),
        walks=True,
        check=_check_zmp_walking,
        wire=_wire_planner,
    ),
    UnifiedZmpWalking: TaskEntry(
        make=lambda task, ctx: UnifiedZmpTask(
            ctx.schedule,
            mpc_config(task.mpc, ctx),
            task.switching,
            task.synthesis_zmp,
            task.capture_penalty,
            task.mpc_on_grid,
            task.mpc_grid_min_first,
        ),
        walks=True,
        check=_check_unified,
    ),
    HumanWalking: TaskEntry(
        make=lambda task, ctx: make_human_walking(task, ctx.scenario.model),
        check=lambda task, scenario: make_human_walking(task, scenario.model),
        phase_output="phase",
        step_output=("walking_state", WALKING_STATE.index("steps")),
        initial_state=lambda task, scenario, plant: orbit_start(task, scenario.model, plant),
        judged_outputs=("centroidal_momentum",),
    ),
}


# The scenario's `task:` field: one tagged variant per entry (`!Stand`, `!ZmpWalking`, ...).
TaskConfig = typing.Union[tuple(TASKS)]  # noqa: UP007 (built from the table)


def task_entry(task) -> TaskEntry:
    """The registry's entry of a scenario's task variant."""
    try:
        return TASKS[type(task)]
    except KeyError:
        known = ", ".join(f"!{t.__name__}" for t in TASKS)
        raise ValueError(f"task {type(task).__name__} is not registered (known: {known})") from None


def task_name(task) -> str:
    """The variant's tag, e.g. "ZmpWalking" (summaries, benches)."""
    return type(task).__name__


def contact_threshold(scenario) -> float:
    """The normal force above which a sole carries weight [N]: the task's switching threshold
    (walking), else the default (metrics judge the run by it)."""
    switching = getattr(scenario.task, "switching", None)
    return switching.contact_force if switching is not None else ContactSwitchConfig().contact_force


def check_task(scenario) -> None:
    """The task's own checks, and the push trigger's: a phase needs a task with a phase."""
    entry = task_entry(scenario.task)
    entry.check(scenario.task, scenario)
    push = scenario.push
    by_phase = hasattr(push.trigger, "tau")  # scenario.AtPhase
    if push.force != 0.0 and by_phase and entry.phase_output is None:
        raise ValueError(
            f"push.trigger: !AtPhase needs a task with a phase; !{task_name(scenario.task)} "
            "has none (use !AtTime)"
        )
    step = getattr(push.trigger, "step", None)
    if push.force != 0.0 and step is not None:
        if entry.step_output is None:
            raise ValueError(
                f"push.trigger.step: !{task_name(scenario.task)} counts no steps (leave it out)"
            )
        if not step >= 0:
            raise ValueError(f"push.trigger.step must be >= 0, got {step}")
