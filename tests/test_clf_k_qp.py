"""The CLF-K-QP (eqs. 55-61) in the human-inspired task: its momentum row against a
finite-difference V_k_dot, R on the PHZD surface, the scenario variant and its checks."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control.angular_momentum import AngularMomentumClf, AngularMomentumRegulation
from drake_biped.control.clf_qp import ClfProblem
from drake_biped.control.robot_model import RobotModel
from drake_biped.scenario import ScenarioError, load_scenario, load_scenario_string
from drake_biped.tasks.human_walking import HumanWalkingTask, load_task_gait

MODEL = "package://drake_biped/amber3_human.urdf"
DIAGRAMS = Path(__file__).parent.parent / "diagrams"
REGULATION = AngularMomentumRegulation(gamma=1.0, epsilon=0.1, relaxation_weight=1.0)


@pytest.fixture
def task(clf_k_task):
    return clf_k_task  # conftest's: the nominal walk's gains


def surface_state(task, fraction, leg="left"):
    s = task.human.surface_state(
        fraction * task.gait.step_time, task.params.v_hip, leg, task.params
    )
    return np.concatenate([s.q, s.v])


def problem_at(task, x, stance="left"):
    snap = task.robot.evaluate(x)
    phase = task.phase(snap, stance)
    target = task.desired_momentum(snap, stance, phase)
    outputs = task.stack(snap, stance, phase)
    return snap, ClfProblem((stance,), outputs, targets={AngularMomentumClf.slack: target})


def test_on_the_surface_the_momentum_is_r(task):
    """R(tau) is the momentum of the ideal state: at a surface state k = R (to the table's
    interpolation), and R_dot is dk/dt along the surface."""
    for fraction in (0.1, 0.4, 0.8):
        snap, problem = problem_at(task, surface_state(task, fraction))
        target = problem.targets["delta_k"]
        assert target.momentum.k == pytest.approx(target.R, abs=1e-4)
        dt = 1e-4
        ahead = task.momentum.evaluate(
            task.robot.evaluate(surface_state(task, fraction + dt / task.gait.step_time))
        )
        tau_dot = float(task.phase(snap, "left").J @ snap.v)
        assert target.R_dot == pytest.approx((ahead.k - target.momentum.k) / dt * tau_dot, rel=2e-2)


def test_the_momentum_row_is_the_rate_of_v_k(task):
    """The K row of the QP (a u - delta_k <= ub, eq. 59) holds V_k_dot + rate V_k: with the QP's
    own accelerations, its V_k_dot matches central differences of (k - R(tau))^2 along
    q + v t + v_dot t^2 / 2 (k and R both evaluated anew at each state)."""
    x = surface_state(task, 0.4)
    nq = task.robot.indices.nq
    x[nq:] += 0.3 * np.random.default_rng(3).normal(size=task.robot.nv)  # k off R
    snap, problem = problem_at(task, x)
    sol = task.qp.solve(snap, problem)
    assert sol.ok, sol.result.status
    term = task.qp.terms[1]
    row = term.row(snap, sol.dynamics, problem)
    assert row.V > 1e-2  # a real momentum error
    predicted = float(row.a @ sol.u) - row.ub - term.rate * row.V  # V_k_dot
    q, v, a = x[:nq], x[nq:], sol.v_dot

    def V_at(t):
        state = np.concatenate([q + v * t + 0.5 * a * t * t, v + a * t])
        s, p = problem_at(task, state)
        target = p.targets["delta_k"]
        return (target.momentum.k - target.R) ** 2

    dt = 1e-5
    finite = (V_at(dt) - V_at(-dt)) / (2 * dt)
    assert predicted == pytest.approx(finite, rel=1e-3, abs=1e-6)
    # and the solution satisfies its own row
    assert predicted <= -term.rate * row.V + sol.slacks["delta_k"] + 1e-6 * (1 + abs(predicted))


def test_the_variant_loads_and_selects_the_extra_block():
    clf_k = load_scenario(DIAGRAMS / "nominal_clf_k_qp.yaml")
    plain = load_scenario(DIAGRAMS / "nominal_clf_qp.yaml")
    assert isinstance(clf_k.task.angular_momentum, AngularMomentumRegulation)
    assert plain.task.angular_momentum is None
    robot = RobotModel(MODEL)
    for scenario, names in ((clf_k, ("u", "delta", "delta_k")), (plain, ("u", "delta"))):
        task = HumanWalkingTask(
            load_task_gait(scenario.task, MODEL), angular_momentum=scenario.task.angular_momentum
        )
        task.build(robot, scenario.controller.qp, scenario.controller.period)
        assert task.qp.layout.names == names
    reg = clf_k.task.angular_momentum
    assert task.regulation is None and reg.rate == pytest.approx(reg.gamma / reg.epsilon)


@pytest.mark.parametrize(
    "section, message",
    [
        ("{gamma: 1.0, epsilon: -0.1}", "task.angular_momentum: epsilon must be positive"),
        ("{gamma: 0.0}", "task.angular_momentum: gamma must be positive"),
        ("{relaxation_weight: -1}", "relaxation_weight must be positive"),
        ("{rate: 3.0}", "unknown key 'task.angular_momentum.rate'"),
    ],
)
def test_bad_gains_are_one_line_scenario_errors(section, message):
    text = (DIAGRAMS / "nominal_clf_k_qp.yaml").read_text()
    start = text.index("  angular_momentum:")
    end = text.index("controller:")
    bad = text[:start] + f"  angular_momentum: {section}\n" + text[end:]
    with pytest.raises(ScenarioError, match=message) as error:
        load_scenario_string(bad)
    assert "\n" not in str(error.value)


def test_the_regulation_checks_its_own_values():
    with pytest.raises(ValueError, match="epsilon"):
        dataclasses.replace(REGULATION, epsilon=0.0)
