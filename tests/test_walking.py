"""ZMP walking: the controller in single support on fixed inputs, and a 2-step walk in the
contact simulation (one forward step and the closing step)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control.controller_io import DIAGNOSTICS, MODES
from drake_biped.diagram import build_diagram
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario

WALK = Path(__file__).parent.parent / "diagrams" / "zmp_walking.yaml"


def _two_steps():
    scenario = load_scenario(WALK)
    gait = dataclasses.replace(scenario.task.gait, num_steps=1)
    task = dataclasses.replace(scenario.task, gait=gait)
    return dataclasses.replace(scenario, task=task, duration=7.5)


def test_single_support_tick_binds_the_zmp_when_the_com_is_pushed(robot):
    built = build_diagram(_two_steps())
    controller, q0 = built.controller, built.initial_positions
    state = np.concatenate([q0, np.zeros(robot.nv)])
    context = controller.CreateDefaultContext()
    context.SetTime(2.0)  # mid-swing of the right foot: left stance
    controller.get_robot_state_input_port().FixValue(context, state)
    controller.GetInputPort("foot_wrench").FixValue(context, [0, 270, 0, 0, 0, 0])
    snap = controller.robot.evaluate(state)
    cfg = controller.config
    # The CLF-QP's ZMP rows take the walk's bounds (controller.qp leaves them to the gait).
    back, front = controller.task.qp.zmp_bounds
    assert (back, front) == (built.schedule.config.zmp_back, built.schedule.config.zmp_front)
    for push, must_bind in ((0.0, False), (0.3, True)):
        controller.GetInputPort("com_reference").FixValue(context, [snap.com[0] + push, 0, 0])
        values = controller.EvalUniquePeriodicDiscreteUpdate(context)
        diag = dict(zip(DIAGNOSTICS, controller.output_value(values, "diagnostics"), strict=True))
        assert diag["mode"] == MODES[("left",)]
        assert diag["qp_ok"] == 1.0
        sol = controller.solve_for(context)
        np.testing.assert_allclose(controller.output_value(values, "actuation"), sol.u, atol=1e-9)
        assert set(sol.wrenches) == {"left"}
        fx, fz, my = sol.wrenches["left"]
        zmp = -my / fz
        assert back - 1e-6 <= zmp <= front + 1e-6
        assert np.all(np.abs(sol.u) <= cfg.torque_limit + 1e-6)
        binds = min(abs(zmp - back), abs(zmp - front)) < 1e-5
        assert binds == must_bind, (push, zmp)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    return run_scenario(_two_steps(), tmp_path_factory.mktemp("walk"), progress=False)


@pytest.mark.slow
def test_two_step_walk_moves_forward_without_falling(walk):
    s = walk.summary
    m = s["metrics"]
    assert not s["fell"]
    assert s["qp_failures"] == 0
    assert m["steps_completed"] == m["steps_scheduled"] == 2
    assert m["distance_walked_m"] > 0.09  # one step length of 0.10 m, then feet together
    assert abs(m["com_final_minus_final_midpoint_m"]) < 0.01


@pytest.mark.slow
def test_two_step_walk_keeps_zmp_feet_and_torques_in_bounds(walk):
    m = walk.summary["metrics"]
    assert m["zmp_excursion_max_m"] < 0.005
    assert m["stance_slip_max_m"] < 0.005
    assert m["stance_sole_pitch_max_rad"] < 0.01
    limit = walk.built.controller.torque_limits.max()
    assert np.all(np.abs(walk.log.u) <= limit + 1e-6)
    assert (walk.output_dir / "zmp.png").is_file()


@pytest.mark.slow
def test_two_step_walk_planner_never_failed(walk):
    assert "mpc_failures" in walk.log.extra  # the separate planner's count is logged
    assert walk.summary["mpc_failures"] == 0
