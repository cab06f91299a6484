"""The QP controller with the unified ZMP task (eq. 37): ports, one tick on fixed inputs, failure
handling, a 2-step walk."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control.controller_io import DIAGNOSTICS, MODES
from drake_biped.diagram import build_diagram
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.unified_zmp import UnifiedZmpTask
from drake_biped.tasks.zmp_tracking import ZMP_TRACKED as TRACKED

DIAGRAMS = Path(__file__).parent.parent / "diagrams"
K = len(TRACKED)
COM_X = TRACKED.index("com_x")


def _scenario(num_steps: int, duration: float, name: str = "unified_qp.yaml"):
    scenario = load_scenario(DIAGRAMS / name)
    gait = dataclasses.replace(scenario.task.gait, num_steps=num_steps)
    task = dataclasses.replace(scenario.task, gait=gait)
    return dataclasses.replace(scenario, task=task, duration=duration)


@pytest.fixture(scope="module")
def built():
    return build_diagram(_scenario(1, 7.0))


def _controller(built, **qp_changes) -> QpController:
    scenario = built.scenario
    task = UnifiedZmpTask(built.schedule, built.controller.task.mpc_config)
    qp = dataclasses.replace(scenario.controller.qp, **qp_changes)
    return QpController(scenario.model, task, qp, scenario.controller.period)


def _fixed_context(controller, built, t: float):
    state = np.concatenate([built.initial_positions, np.zeros(controller.robot.nv)])
    context = controller.CreateDefaultContext()
    context.SetTime(t)
    controller.get_robot_state_input_port().FixValue(context, state)
    return context, controller.robot.evaluate(state)


def test_ports(built):
    controller = built.controller
    assert isinstance(controller.task, UnifiedZmpTask)
    names = [controller.get_input_port(i).get_name() for i in range(controller.num_input_ports())]
    assert names == ["robot_state", "foot_wrench"]
    assert controller.GetInputPort("robot_state").size() == 18
    assert controller.GetInputPort("foot_wrench").size() == 6
    sizes = {
        controller.get_output_port(i).get_name(): controller.get_output_port(i).size()
        for i in range(controller.num_output_ports())
    }
    state = sizes.pop("state")  # the one group: the outputs below, then memory and warm start
    assert state > sum(sizes.values())
    assert sizes == {
        "actuation": 6,
        "diagnostics": len(DIAGNOSTICS),
        "output_tracking": 3 * K,
        "zmp_reference": 3,
        "com_reference": 3,
    }


def test_diagram_wires_the_unified_controller_without_a_planner(built):
    diagram = built.diagram
    assert not diagram.HasSubsystemNamed("planner")
    assert built.planner is None
    assert {"zmp_reference", "com_reference", "output_tracking"} <= set(built.loggers)


@pytest.mark.parametrize("t, stance", [(0.5, ("left", "right")), (2.0, ("left",))])
def test_one_tick_on_fixed_inputs(built, t, stance):
    controller = built.controller
    context, snap = _fixed_context(controller, built, t)
    if len(stance) == 1:  # mid-swing of the right foot, the left one carries the weight
        controller.GetInputPort("foot_wrench").FixValue(context, [0, 270, 0, 0, 0, 0])
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    u = controller.output_value(values, "actuation")
    diag = dict(zip(DIAGNOSTICS, controller.output_value(values, "diagnostics"), strict=True))
    assert diag["qp_ok"] == 1.0 and diag["num_failures"] == 0.0
    assert diag["mode"] == MODES[stance]

    sol = controller.solve_for(context)  # what the tick computed, from the same context
    np.testing.assert_allclose(u, sol.u, atol=1e-9)
    assert set(sol.clf.wrenches) == set(stance)
    assert sol.com_accel == pytest.approx(sol.lipm_accel, abs=1e-8)

    memory = controller.memory(values)
    # The LIPM's ZMP, time-stamped: at the COM now (at rest), moving at U_0.
    assert memory["lipm_zmp"] == snap.com[0] and memory["lipm_time"] == t
    assert memory["lipm_rate"] == sol.U[0]
    assert sol.next_zmp_state == pytest.approx(snap.com[0] + controller.period * sol.U[0])
    assert memory["com0_z"] == snap.com[1]
    zmp_ref = controller.output_value(values, "zmp_reference")
    lo, hi = built.schedule.zmp_bounds(t)
    np.testing.assert_allclose(zmp_ref, [sol.zmp, lo, hi], atol=1e-12)
    assert lo <= zmp_ref[0] <= hi
    com_ref = controller.output_value(values, "com_reference")
    np.testing.assert_allclose(com_ref, [snap.com[0], 0.0, sol.lipm_accel], atol=1e-9)
    tracking = controller.output_value(values, "output_tracking")
    assert tracking[2 * K + COM_X] == 0.0  # COM x is planned, not tracked
    active = tracking[2 * K :] > 0.5
    assert active.sum() == (2 if len(stance) == 2 else 5)


def test_outputs_are_the_held_state(built):
    controller = built.controller
    context, _ = _fixed_context(controller, built, 0.5)
    for port in ("actuation", "zmp_reference", "com_reference"):
        value = controller.GetOutputPort(port).Eval(context)
        assert np.all(np.isfinite(value)) and np.all(value == 0.0), port  # nothing solved yet


def test_failed_tick_holds_torques_and_counts(built):
    controller = _controller(built, min_normal_force=1000.0)  # 30 N m cannot push 2000 N
    context, snap = _fixed_context(controller, built, 0.5)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    diag = dict(zip(DIAGNOSTICS, controller.output_value(values, "diagnostics"), strict=True))
    assert diag["qp_ok"] == 0.0 and diag["num_failures"] == 1.0
    np.testing.assert_array_equal(controller.output_value(values, "actuation"), np.zeros(6))
    memory = controller.memory(values)
    assert memory["lipm_zmp"] == pytest.approx(snap.com[0])  # the LIPM at rest
    for i in range(values.num_groups()):
        assert np.all(np.isfinite(values.get_vector(i).value())), i


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    # Two forward steps and the closing one: 1 + 3 x 3 + 1 s. No figures: none is checked here
    # (the record's figures: tests/test_standing.py, the ZMP walk's: tests/test_walking.py).
    out = tmp_path_factory.mktemp("unified")
    return run_scenario(_scenario(2, 11.0), out, progress=False, save_figures=False)


@pytest.mark.slow
def test_two_step_unified_walk(walk):
    s, m = walk.summary, walk.summary["metrics"]
    assert not s["fell"]
    assert s["qp_failures"] == 0
    assert m["steps_completed"] == m["steps_scheduled"] == 3
    assert m["distance_walked_m"] > 0.19  # two steps of 0.10 m, then feet together
    assert abs(m["com_final_minus_final_midpoint_m"]) < 0.01
    assert m["zmp_excursion_max_m"] < 0.005  # the plant's ZMP inside the support polygon
    assert m["stance_slip_max_m"] < 0.005
    limit = walk.built.controller.torque_limits.max()
    assert np.all(np.abs(walk.log.u) <= limit + 1e-6)
    # The synthesis ZMP the full model was asked for stayed inside the schedule's support.
    zmp, lo, hi = walk.log.extra["zmp_reference"][1:].T
    assert np.all(zmp >= lo - 1e-6) and np.all(zmp <= hi + 1e-6)


def test_lipm_zmp_follows_time_not_tick_count(built):
    """A repeated tick at the same time (initialization, then the periodic event at t = 0)
    leaves the LIPM's ZMP where it is; a later tick sees it moved by (t' - t) U_0."""
    controller = built.controller
    context, snap = _fixed_context(controller, built, 0.5)
    for _ in range(2):
        values = controller.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(values)
    memory = controller.memory(values)
    assert memory["lipm_zmp"] == snap.com[0] and memory["lipm_time"] == 0.5
    context.SetTime(0.501)
    sol = controller.solve_for(context)
    assert sol.mpc.x0[2] == pytest.approx(snap.com[0] + 0.001 * memory["lipm_rate"], abs=1e-15)
