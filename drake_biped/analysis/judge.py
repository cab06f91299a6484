"""Judging a record: the summary and metrics of a run from its log and its scenario alone.

A saved record (log.npz, `records.load_log`) and the scenario it ran are all it takes: the
plant's kinematics, the walk's schedule and the soles' reach are rebuilt from the scenario
(`run_geometry`), so a run can be re-judged and its figures redrawn without re-simulating
(apps/redraw.py).
"""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from drake_biped.analysis import metrics
from drake_biped.analysis.metrics import SupportGeometry
from drake_biped.analysis.records import LogKinematics, RunLog, log_kinematics, tick_statistics
from drake_biped.diagram import initial_pose, make_schedule
from drake_biped.planning.gait import GaitSchedule
from drake_biped.plant import add_simulation_plant, sole_extent
from drake_biped.scenario import Scenario
from drake_biped.tasks.registry import contact_threshold, task_entry, task_name


@dataclasses.dataclass
class RunGeometry:
    """What judging a log needs besides it: the simulation plant, the walk, the soles' reach
    and the contact threshold."""

    plant: MultibodyPlant
    schedule: GaitSchedule | None
    support: SupportGeometry
    contact_force: float  # [N]


def run_geometry(scenario: Scenario) -> RunGeometry:
    """The RunGeometry of `scenario`, built as build_diagram builds the plant and the walk."""
    plant, scene_graph, _ = add_simulation_plant(
        DiagramBuilder(), scenario.model, scenario.plant_config
    )
    q0 = initial_pose(plant, scenario)
    walks = task_entry(scenario.task).walks
    schedule = make_schedule(plant, q0, scenario.task.gait) if walks else None
    support = SupportGeometry(*sole_extent(plant, scene_graph))
    return RunGeometry(plant, schedule, support, contact_threshold(scenario))


def judge(log: RunLog, geometry: RunGeometry) -> tuple[dict, LogKinematics]:
    """(metrics, kinematics) of a log (metrics.evaluate)."""
    kinematics = log_kinematics(geometry.plant, log.q, log.extra.get("com"))  # (computed once)
    found = metrics.evaluate(
        log, kinematics, geometry.schedule, geometry.support, geometry.contact_force
    )
    return found, kinematics


def summarize(scenario: Scenario, log: RunLog, run: dict, found: dict) -> dict:
    """The summary.json of a run: the scenario, the run's timing and fall (`run`: sim_time_s,
    wall_time_s, fell, fall, stopped_early), the log's tick statistics and failures, and the
    metrics `found` (judge)."""
    wall = run["wall_time_s"]
    return {
        "scenario": scenario.name,
        "model": scenario.model,
        "task": task_name(scenario.task),
        "solver": scenario.controller.qp.solver,
        "sim_time_s": run["sim_time_s"],
        "wall_time_s": wall,
        "real_time_factor": run["sim_time_s"] / wall if wall > 0 else float("nan"),
        **tick_statistics(log),
        "qp_failures": int(log.diagnostic("num_failures")[-1]) if len(log.t) else 0,
        # The separate LIPM-MPC's failed re-plans (it keeps its last plan); the unified QP's MPC
        # is inside its QP, counted in qp_failures.
        "mpc_failures": int(log.extra["mpc_failures"][-1, 0]) if "mpc_failures" in log.extra else 0,
        "relaxed_at_torque_limit_ticks": int(np.sum(log.diagnostic("relaxed_at_torque_limit"))),
        "fell": run["fell"],
        "fall": run["fall"],
        "stopped_early": run["stopped_early"],
        "metrics": found,
    }
