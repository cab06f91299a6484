"""The HumanWalking task (tasks/human_walking.py): its ports, the gait's post-impact start, a
snapshot QP on the surface of eq. (51), and the stance switch on a measured touchdown."""

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.model_params import LEGS
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.human_walking import (
    WALKING_STATE,
    HumanSwitching,
    HumanWalking,
    HumanWalkingTask,
    load_task_gait,
    periodic_orbit_state,
)

MODEL = "package://drake_biped/amber3_human.urdf"
CONFIG = ClfQpConfig(min_normal_force=20.0)
TOUCHDOWN = 100.0  # [N] above the switching threshold (50 N)


@pytest.fixture(scope="module")
def setup():
    gait = load_task_gait(HumanWalking(), MODEL)
    controller = QpController(MODEL, HumanWalkingTask(gait, HumanSwitching()), CONFIG)
    return gait, controller


def surface(controller, gait, fraction):
    """The state on the surface at tau = fraction x step time, hip at v_hip, left stance."""
    task = controller.task
    s = task.human.surface_state(fraction * gait.step_time, gait.v_hip, "left", gait.params)
    return np.concatenate([s.q, s.v]), s.vdot


def tick(controller, state, swing_fz=0.0, t=1.0):
    """One periodic update from a fresh context (stance left): the updated discrete state."""
    context = controller.CreateDefaultContext()
    context.SetTime(t)
    controller.GetInputPort("robot_state").FixValue(context, state)
    wrench = np.zeros(3 * len(LEGS))
    wrench[1] = 700.0  # the stance (left) sole carries the robot
    wrench[3 * 1 + 1] = swing_fz
    controller.GetInputPort("foot_wrench").FixValue(context, wrench)
    return context, controller.EvalUniquePeriodicDiscreteUpdate(context)


def test_ports(setup):
    gait, controller = setup
    nx = controller.robot.indices.nq + controller.robot.indices.nv
    assert controller.GetInputPort("foot_wrench").size() == 6
    sizes = {"phase": 1, "walking_state": len(WALKING_STATE), "ideal_state": nx}
    for name, size in sizes.items():
        assert controller.GetOutputPort(name).size() == size
    assert controller.task.tracked[0] == "hip_velocity" and len(controller.task.tracked) == 6


def test_start_is_the_post_impact_state_on_the_surface(setup):
    gait, controller = setup
    robot, task = controller.robot, controller.task
    state = periodic_orbit_state(robot, gait)
    nq = robot.indices.nq
    values = task.human.evaluate(state[:nq], state[nq:], gait.stance, gait.params)
    assert abs(values.tau) < 1e-6  # p_hip = p_hip^+
    np.testing.assert_allclose(values.y2, 0.0, atol=1e-6)  # PHZD: on the surface ...
    np.testing.assert_allclose(values.J2 @ state[nq:], 0.0, atol=1e-6)  # ... and its rates
    snap = robot.evaluate(state)
    assert snap.soles[gait.stance].pose == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
    # The impact keeps only part of the hip velocity (the gait's recorded ratio).
    assert values.y1 + gait.v_hip == pytest.approx(gait.hip_velocity_ratio * gait.v_hip, rel=1e-6)


def test_on_the_surface_the_clf_holds_without_relaxation(setup):
    gait, controller = setup
    state, vdot = surface(controller, gait, 0.4)
    context, _ = tick(controller, state)
    solution = controller.solve_for(context)
    assert solution.ok
    # delta = 0 up to the interior point's tolerance (1e-6 V/s raw is ~3e-10 in the solver's
    # row, normalized by lambda_max(P_eps) ~ 4e3; a relaxed tick has delta ~ V_dot, far above).
    assert solution.V < 1e-12 and solution.delta < 1e-5
    # Zero error, zero output accelerations: the gait's own accelerations, within the limits.
    # (to the torque regularization r_u |u|^2: 1e-4 relative)
    np.testing.assert_allclose(solution.v_dot, vdot, rtol=1e-3, atol=1e-2)
    assert np.all(np.abs(solution.u) < controller.torque_limits)


def test_stance_switches_on_a_confirmed_touchdown_and_tau_restarts(setup):
    gait, controller = setup
    state, _ = surface(controller, gait, 0.95)
    _, before = tick(controller, state, swing_fz=0.0)
    assert controller.memory(before)["stance"] == LEGS.index("left")
    assert controller.output_value(before, "phase")[0] == pytest.approx(0.95 * gait.step_time)
    _, after = tick(controller, state, swing_fz=TOUCHDOWN, t=2.5)
    memory = controller.memory(after)
    assert memory["stance"] == LEGS.index("right")
    assert memory["steps"] == 1 and memory["touchdown_time"] == 2.5
    # tau is the hip over the new stance ankle: near the step's start, not its end.
    tau = controller.output_value(after, "phase")[0]
    assert tau < 0.2 * gait.step_time
    walking = controller.output_value(after, "walking_state")
    assert walking[WALKING_STATE.index("stance")] == LEGS.index("right")
    assert walking[WALKING_STATE.index("tau")] == tau


def test_no_switch_early_in_the_step(setup):
    gait, controller = setup
    state, _ = surface(controller, gait, 0.2)  # the swing foot brushes the ground
    _, after = tick(controller, state, swing_fz=TOUCHDOWN)
    assert controller.memory(after)["stance"] == LEGS.index("left")
    assert controller.memory(after)["steps"] == 0


def test_ideal_state_follows_the_phase(setup):
    gait, controller = setup
    state, _ = surface(controller, gait, 0.4)
    _, after = tick(controller, state)
    ideal = controller.output_value(after, "ideal_state")
    np.testing.assert_allclose(ideal, state, atol=1e-5)  # a table, interpolated


def test_a_gait_of_another_model_is_refused():
    from drake_biped.scenario import ScenarioError, load_scenario_string

    text = (
        "model: package://drake_biped/amber3_human.urdf\n"
        "task: !HumanWalking {gait: models/gaits/amber3.yaml}\n"
    )
    with pytest.raises(ScenarioError, match="amber3"):
        load_scenario_string(text)


def test_the_walk_starts_on_the_orbit_in_the_diagram():
    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario_string

    text = "model: package://drake_biped/amber3_human.urdf\ntask: !HumanWalking {}\n"
    built = build_diagram(load_scenario_string(text))
    gait = load_task_gait(HumanWalking(), MODEL)
    state = periodic_orbit_state(built.controller.robot, gait)
    nq = built.plant.num_positions()
    np.testing.assert_array_equal(built.initial_positions, state[:nq])
    np.testing.assert_array_equal(built.initial_velocities, state[nq:])
    assert built.diagram.HasOutputPort("robot_state")


def tick_after_switch(controller, state, lifted, swing_fz=TOUCHDOWN):
    """One update with stance left right after a switch: the swing (right) sole lifted off
    since or not."""
    context = controller.CreateDefaultContext()
    context.SetTime(1.0)
    controller.set_memory(context, {"swing_lifted": float(lifted), "touchdown_time": 0.99})
    controller.GetInputPort("robot_state").FixValue(context, state)
    wrench = np.zeros(3 * len(LEGS))
    wrench[1], wrench[3 * 1 + 1] = 700.0, swing_fz
    controller.GetInputPort("foot_wrench").FixValue(context, wrench)
    return controller.memory(controller.EvalUniquePeriodicDiscreteUpdate(context))


def test_the_stance_does_not_flip_back_before_the_swing_sole_lifts_off(setup):
    # A robot pushed far over its new stance foot has a large tau at once while the old stance
    # sole still carries load: no switch until that sole has lifted off; then a quick step
    # (10 ms after the last touchdown here) counts.
    gait, controller = setup
    state, _ = surface(controller, gait, 0.95)
    loaded = tick_after_switch(controller, state, lifted=False)
    assert loaded["stance"] == LEGS.index("left") and loaded["swing_lifted"] == 0.0
    lifting = tick_after_switch(controller, state, lifted=False, swing_fz=10.0)
    assert lifting["stance"] == LEGS.index("left") and lifting["swing_lifted"] == 1.0
    quick = tick_after_switch(controller, state, lifted=True)
    assert quick["stance"] == LEGS.index("right") and quick["swing_lifted"] == 0.0
    assert quick["steps"] == 1
