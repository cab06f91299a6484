"""The one QP controller (systems/qp_controller.py) with the standing task, on fixed inputs:
FixValue + one discrete update; the shell's failure handling; a fourth task added in the test
module alone (task, registry entry, scenario)."""

import dataclasses

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.control.outputs import OutputBuilder
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.systems.qp_controller import QpController
from drake_biped.tasks.base import Plan, Task
from drake_biped.tasks.stand import STAND_TRACKED, StandTask

G = 9.81


def _context(controller, state, com0=None):
    context = controller.CreateDefaultContext()
    controller.get_robot_state_input_port().FixValue(context, state)
    if com0 is not None:  # the standing task's captured COM, as if from an earlier tick
        controller.set_memory(context, {"com0_x": com0[0], "com0_z": com0[1]})
    return context


def _tick(controller, context):
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    u = controller.output_value(values, "actuation")
    diag = dict(zip(DIAGNOSTICS, controller.output_value(values, "diagnostics"), strict=True))
    sol = controller.solve_for(context)
    if diag["qp_ok"]:
        np.testing.assert_allclose(u, sol.u, atol=1e-9)  # the tick emits what solve_for reports
    return u, diag, sol, values


def _config(**kwargs):
    return ClfQpConfig(torque_limit=30.0, **kwargs)


@pytest.fixture(scope="module", params=["clarabel", "osqp"])
def controller(request):
    return QpController(DEFAULT_MODEL, StandTask(), _config(solver=request.param))


def test_ports(controller):
    assert controller.get_input_port(0).get_name() == "robot_state"
    assert controller.num_input_ports() == 1  # standing needs nothing else
    assert controller.get_input_port(0).size() == 18
    assert controller.GetOutputPort("output_tracking").size() == 3 * len(STAND_TRACKED)
    assert controller.GetOutputPort("actuation").size() == 6
    assert controller.GetOutputPort("diagnostics").size() == len(DIAGNOSTICS)


def test_holds_the_robot_at_rest(controller, robot, stance_state):
    snap = robot.evaluate(stance_state)
    u, diag, sol, values = _tick(controller, _context(controller, stance_state))
    assert diag["qp_ok"] == 1.0 and diag["num_failures"] == 0
    assert diag["clf_value"] == pytest.approx(0.0, abs=1e-12)
    assert diag["relaxed_at_torque_limit"] == 0.0
    weight = robot.plant.CalcTotalMass(robot.context) * G
    total_fz = sum(w[1] for w in sol.wrenches.values())
    assert total_fz == pytest.approx(weight, rel=1e-3)
    # At rest on target: no acceleration of the COM.
    np.testing.assert_allclose(snap.J_com @ sol.v_dot + snap.com_Jdot_v, 0.0, atol=1e-3)
    assert np.all(np.abs(u) < 30.0)
    # The first tick captured the COM in the task's memory; tracking reports it.
    memory = controller.memory(values)
    assert (memory["com0_x"], memory["com0_z"]) == tuple(snap.com)
    tracking = controller.output_value(values, "output_tracking")
    np.testing.assert_allclose(tracking[3:6], snap.com.tolist() + [0.0])  # desired
    np.testing.assert_array_equal(tracking[6:], 1.0)  # all active


def test_far_target_saturates_within_limits(controller, stance_state):
    snap = controller.robot.evaluate(stance_state)
    # Ask for the COM 20 cm ahead: the QP must respect torque, friction and ZMP rows.
    context = _context(controller, stance_state, com0=(snap.com[0] + 0.2, snap.com[1]))
    u, diag, sol, _ = _tick(controller, context)
    cfg = controller.config
    back, front = controller.task.qp.zmp_bounds  # standing: the source's (-0.05, 0.15)
    assert (back, front) == (-0.05, 0.15)
    assert diag["qp_ok"] == 1.0
    assert np.all(np.abs(u) <= cfg.torque_limit + 1e-4)
    binding = []
    for fx, fz, my in sol.wrenches.values():
        zmp = -my / fz
        assert back - 1e-4 <= zmp <= front + 1e-4
        assert abs(fx) <= cfg.friction * fz + 1e-3
        assert fz >= cfg.min_normal_force - 1e-4
        binding.append(min(abs(zmp - back), abs(zmp - front)))
    torque_binds = np.max(np.abs(u)) > cfg.torque_limit - 1e-3
    assert torque_binds or min(binding) < 1e-4, "a limit must bind for so far a target"
    assert diag["clf_relaxation"] > 0.0  # the CLF condition had to be relaxed
    # ... and the diagnostics flag a relaxation with a torque at its limit.
    assert diag["relaxed_at_torque_limit"] == float(torque_binds)


def test_infeasible_qp_holds_last_torques_and_counts(stance_state):
    # 1000 N under each foot cannot be pushed with 30 N m joints: the QP is infeasible.
    controller = QpController(DEFAULT_MODEL, StandTask(), _config(min_normal_force=1000.0))
    u, diag, sol, _ = _tick(controller, _context(controller, stance_state))
    assert diag["qp_ok"] == 0.0
    assert diag["num_failures"] == 1.0
    np.testing.assert_array_equal(u, np.zeros(6))  # the held (initial) torques, never NaN


def test_a_non_finite_state_is_a_counted_failure(controller, stance_state):
    state = stance_state.copy()
    state[-1] = np.nan
    values = controller.EvalUniquePeriodicDiscreteUpdate(_context(controller, state))
    diag = dict(zip(DIAGNOSTICS, controller.output_value(values, "diagnostics"), strict=True))
    assert diag["qp_ok"] == 0.0 and diag["num_failures"] == 1.0
    np.testing.assert_array_equal(controller.output_value(values, "actuation"), 0.0)


class _BrokenTask(StandTask):
    """Tracks an output stack of the wrong size: a programming error."""

    def plan(self, tick):
        outputs = OutputBuilder(self.robot, tick.snap).com_z((0.8, 0.0, 0.0)).build()
        return Plan(ClfProblem(BOTH, outputs))


def test_a_programming_error_raises_instead_of_counting(stance_state):
    controller = QpController(DEFAULT_MODEL, _BrokenTask(), _config())
    with pytest.raises(ValueError, match="tracks 0 \\+ 3 outputs"):
        controller.EvalUniquePeriodicDiscreteUpdate(_context(controller, stance_state))


def test_default_torque_limits_are_the_models(stance_state):
    controller = QpController(DEFAULT_MODEL, StandTask(), ClfQpConfig())
    np.testing.assert_array_equal(controller.torque_limits, 71.5)  # amber3.urdf's effort limits
    np.testing.assert_array_equal(controller.task.qp.torque_limits, 71.5)


def test_standing_target_is_captured_once(stance_state):
    """The COM target is the COM of the first tick: after the robot drifts 1 cm the target stays
    where it was, so the controller pulls the COM back."""
    controller = QpController(DEFAULT_MODEL, StandTask(), _config())
    context = controller.CreateDefaultContext()
    port = controller.get_robot_state_input_port()
    port.FixValue(context, stance_state)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    com0 = controller.robot.evaluate(stance_state).com.copy()
    moved = stance_state.copy()
    moved[0] += 0.01  # the base (and the COM) 1 cm forward
    port.FixValue(context, moved)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    tracking = controller.GetOutputPort("output_tracking").Eval(context)
    k, i = len(STAND_TRACKED), STAND_TRACKED.index("com_x")
    assert tracking[k + i] == pytest.approx(com0[0], abs=1e-12)  # desired: the first COM
    assert tracking[i] == pytest.approx(com0[0] + 0.01, abs=1e-9)  # actual: moved


def test_bad_period():
    with pytest.raises(ValueError, match="period must be positive"):
        QpController(DEFAULT_MODEL, StandTask(), _config(), period=0.0)


# ---- a fourth task, added here alone: its module (this class), its variant and registry entry
# (below), a scenario (the YAML string). Nothing else in the package changes.
class LeanTask(Task):
    """Stands and leans the torso forward by `pitch` [rad] (a task with its own input-free
    target and memory), the COM held where it started.

    COM x must be tracked too: without it the QP leaves the COM's horizontal motion to the
    torque regularization alone (the tracking cost's u-Hessian then has four eigenvalues at
    2 r_u = 2e-6 and a condition number of 3e7), and the robot, an inverted pendulum, falls
    backwards (base x -0.025 -> -0.29 m in 1 s with Clarabel, -0.34 m with DAQP) until its
    legs reach their limit; the two solvers stop at different points of that flat valley
    (Clarabel at its default tolerance 0.27 N m from the exact minimizer, DAQP within 4e-9
    N m), so the fall runs at different speeds and the torso, checked at 1 s, was caught off its
    target with DAQP (0.0622 rad) just as its fall reached the legs' limit (README "Timing")."""

    tracked = ("com_x", "com_z", "torso_pitch")
    memory = (("com0_x", np.nan), ("com0_z", np.nan))

    def __init__(self, pitch: float):
        self.pitch = pitch

    def build(self, robot, config, period):
        self.robot = robot
        limits = robot.torque_limits(config.torque_limit)
        self.qp = ClfQp(config, robot.B, {BOTH: 3}, torque_limits=limits)
        return self.qp.layout.size

    def plan(self, tick):
        if np.isnan(self.mem(tick, "com0_z")):
            self.set_mem(tick, "com0_x", tick.snap.com[0])
            self.set_mem(tick, "com0_z", tick.snap.com[1])
        builder = OutputBuilder(self.robot, tick.snap).com_x((self.mem(tick, "com0_x"), 0, 0))
        builder.com_z((self.mem(tick, "com0_z"), 0, 0))
        outputs = builder.torso_pitch((self.pitch, 0.0, 0.0)).build()
        return Plan(ClfProblem(BOTH, outputs))

    def solve(self, tick, plan, warm):
        return self.qp.solve(tick.snap, plan.problem, warm)


@dataclasses.dataclass
class Lean:
    pitch: float = 0.05  # [rad]


@pytest.fixture
def lean_registered(monkeypatch):
    from drake_biped import scenario as scenario_module
    from drake_biped.tasks import registry

    monkeypatch.setitem(
        registry.TASKS, Lean, registry.TaskEntry(make=lambda task, ctx: LeanTask(task.pitch))
    )
    fields = {f.name: f for f in dataclasses.fields(scenario_module.Scenario)}
    task_type = scenario_module.TaskConfig | Lean
    schema = dataclasses.make_dataclass(
        "Scenario",
        [(name, task_type if name == "task" else f.type, f) for name, f in fields.items()],
    )
    monkeypatch.setattr(scenario_module, "Scenario", schema)
    return scenario_module


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["daqp", "clarabel"])
def test_a_fourth_task_plugs_in_through_the_registry(lean_registered, tmp_path, solver):
    from drake_biped.run import run_scenario

    text = (
        "name: lean\nduration: 1.0\ntask: !Lean {pitch: 0.05}\n"
        f"controller: {{qp: {{torque_limit: 30.0, solver: {solver}}}}}"
    )
    scenario = lean_registered.load_scenario_string(text)
    result = run_scenario(scenario, tmp_path, progress=False, save_figures=False)
    assert not result.summary["fell"] and result.summary["qp_failures"] == 0
    assert result.log.tracked == ("com_x", "com_z", "torso_pitch")
    tracking = result.log.tracking()
    actual, desired, active = tracking["torso_pitch"]
    assert np.all(active) and np.all(desired == 0.05)
    assert abs(actual[-1] - 0.05) < 1e-3  # the torso leans as asked
    com_x, com_x0, _ = tracking["com_x"]
    assert np.max(np.abs(com_x - com_x0)) < 5e-3  # and the COM stays over the feet
    with pytest.raises(lean_registered.ScenarioError, match="unknown key 'task.gait'"):
        lean_registered.load_scenario_string("task: !Lean {gait: {}}")
