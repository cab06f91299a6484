import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.control.robot_model import RobotModel
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc_problem import MpcConfig
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.pose import standing_pose


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return RobotModel(DEFAULT_MODEL)


@pytest.fixture(scope="session")
def stance_state(robot) -> np.ndarray:
    """A standing state at rest: hip 0.80 m high, COM 3 cm ahead of the ankles."""
    q = standing_pose(robot.plant, 0.80, 0.03)
    return np.concatenate([q, np.zeros(robot.nv)])


@pytest.fixture(scope="session")
def clf_k_task():
    """The CLF-K-QP's task (tasks/human_walking.py) with the nominal walk's gains
    (diagrams/nominal_clf_k_qp.yaml), built on the human model: test_clf_k_qp and
    test_human_compiled."""
    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.control.clf_qp import ClfQpConfig
    from drake_biped.scenario import load_scenario
    from drake_biped.tasks.human_walking import HumanWalkingTask, load_task_gait

    scenario = load_scenario(DIAGRAMS / "nominal_clf_k_qp.yaml")
    gait = load_task_gait(scenario.task, scenario.model)
    task = HumanWalkingTask(gait, angular_momentum=scenario.task.angular_momentum)
    task.build(RobotModel(scenario.model), ClfQpConfig(min_normal_force=20.0), 0.001)
    return task


@pytest.fixture(scope="module")
def standing(robot):
    """A standing pose (hip 0.83 m) in motion (a random velocity) evaluated, and a two-step
    gait from its soles: the unified QP's tests (test_unified_grid, test_unified_incremental).
    (Module-scoped: the snapshot is each module's own.)"""
    q = standing_pose(robot.plant, 0.83, 0.0)
    state = np.concatenate([q, np.zeros(robot.nv)])
    state[len(q) :] = 0.3 * np.random.default_rng(2).normal(size=robot.nv)  # in motion
    snap = robot.evaluate(state)
    gait = GaitConfig(num_steps=2, zmp_back=-0.035, zmp_front=0.135)
    schedule = GaitSchedule(gait, snap.soles["left"].pose[0], snap.soles["right"].pose[0])
    return snap, schedule


@pytest.fixture(scope="module")
def four_steps() -> GaitSchedule:
    """A four-step walk's schedule (soles at x = -0.02, 0.02 m): the unified QP's MPC tests
    (test_unified_grid, test_unified_incremental). Not `schedule`: test_gait, test_lipm_mpc and
    test_contact_mode each have a `schedule` of their own. (Module-scoped, as theirs were.)"""
    return GaitSchedule(GaitConfig(num_steps=4, zmp_back=-0.035, zmp_front=0.135), -0.02, 0.02)


@pytest.fixture(scope="module")
def at_rest(robot):
    """A standing pose (hip 0.83 m) at rest evaluated, a two-step gait from its soles and the
    unified QP's MPC and CLF-QP configs: (snap, schedule, mpc, clf) of test_unified_qp and
    test_unified_capture_penalty. (Module-scoped: the snapshot is each module's own.)"""
    snap = robot.evaluate(
        np.concatenate([standing_pose(robot.plant, 0.83, 0.0), np.zeros(robot.nv)])
    )
    gait = GaitConfig(num_steps=2, zmp_back=-0.035, zmp_front=0.135)
    schedule = GaitSchedule(gait, snap.soles["left"].pose[0], snap.soles["right"].pose[0])
    mpc = MpcConfig(com_height=float(snap.com[1]))
    clf = ClfQpConfig(zmp_back=-0.035, zmp_front=0.135, torque_limit=30.0)
    return snap, schedule, mpc, clf


def moving_state(robot: RobotModel, seed: int) -> np.ndarray:
    """A standing pose tilted and bent at random (torso pitch, every joint) with a random
    velocity: a state that moves every term of the robot's evaluation."""
    rng = np.random.default_rng(seed)
    q = standing_pose(robot.plant, 0.80, 0.03)
    q[robot.indices.base_pitch] = 0.3 * rng.normal()
    q[3:] += 0.2 * rng.normal(size=len(q) - 3)
    return np.concatenate([q, rng.normal(size=robot.nv)])


# Diagnostics that time the machine (wall clock), not the run.
WALL_CLOCK = ("qp_solve_time", "tick_time")


def log_signals(log) -> dict[str, np.ndarray]:
    """A run log's arrays (t, q, v, u, foot wrenches, the diagnostics less their wall-clock
    entries, other contacts, the task's extra logs by name): what two runs that should be
    the same run must log to the bit (tests/test_repeat.py, tests/test_loop_identity.py)."""
    keep = [i for i, name in enumerate(DIAGNOSTICS) if name not in WALL_CLOCK]
    arrays = {
        "t": log.t,
        "q": log.q,
        "v": log.v,
        "u": log.u,
        "foot_wrench": log.foot_wrench,
        "diagnostics": log.diagnostics[:, keep],
        "other_contacts": log.other_contacts,
    }
    assert not arrays.keys() & log.extra.keys(), "an extra log named like a base array"
    return arrays | log.extra


def three_human_steps(path):
    """The human-inspired walk of the scenario file `path` simulated for three touchdowns and a
    little more (the steps take ~6 % longer than the gait's) and judged: (scenario, gait,
    simulation, judge_human_walking's summary), the walk upright, without a QP failure, three
    steps or more (test_human_walking_walk, test_clf_k_qp_walk)."""
    import dataclasses

    from drake_biped.analysis.human_walking import judge_human_walking
    from drake_biped.run import simulate
    from drake_biped.scenario import load_scenario
    from drake_biped.tasks.human_walking import load_task_gait

    scenario = load_scenario(path)
    gait = load_task_gait(scenario.task, scenario.model)
    scenario = dataclasses.replace(scenario, duration=3.3 * gait.step_time * 1.1)
    simulation = simulate(scenario, progress=False)
    s = judge_human_walking(simulation.log, gait, simulation.run).summary
    assert not s["fell"] and s["qp_failures"] == 0
    assert s["steps"] >= 3
    return scenario, gait, simulation, s
