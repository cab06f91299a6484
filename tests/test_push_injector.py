import dataclasses

import numpy as np
import pytest

from drake_biped.plant import DEFAULT_MODEL, make_control_plant
from drake_biped.scenario import AtPhase, AtTime, OnDemand
from drake_biped.systems.push_injector import PushInjector


@pytest.fixture(scope="module")
def plant():
    return make_control_plant(DEFAULT_MODEL)


@pytest.mark.parametrize("t, expected", [(0.99, 0.0), (1.0, 700.0), (1.049, 700.0), (1.05, 0.0)])
def test_pushes_the_torso_only_inside_its_window(plant, t, expected):
    injector = PushInjector(plant, 700.0, AtTime(time=1.0), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    context.SetTime(t)
    (push,) = injector.GetOutputPort("applied_spatial_force").Eval(context)
    assert push.body_index == plant.GetBodyByName("torso").index()
    np.testing.assert_allclose(push.p_BoBq_B, [0.0, 0.0, 0.25])
    np.testing.assert_allclose(push.F_Bq_W.translational(), [expected, 0.0, 0.0])
    np.testing.assert_allclose(push.F_Bq_W.rotational(), 0.0)


def test_negative_duration_is_rejected(plant):
    with pytest.raises(ValueError, match="push duration must be >= 0"):
        PushInjector(plant, 1.0, AtTime(), duration=-1.0, height=0.0)


def test_a_phase_trigger_starts_the_push_when_the_phase_is_reached(plant):
    """The chapter's push at rho(theta) = 0.21: checked every period, latched, then timed.

    The check at t latches the push from the next tick on: the plant's update at t has read
    this tick's force already, and the push keeps all of its duration (50 ticks of 1 ms)."""
    injector = PushInjector(plant, 700.0, AtPhase(tau=0.21), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    port = injector.GetOutputPort("applied_spatial_force")
    cases = ((0.10, 0.20, False), (0.20, 0.21, False), (0.201, 0.21, True), (0.24, 0.30, True))
    for t, tau, pushing in cases:
        context.SetTime(t)
        injector.GetInputPort("phase").FixValue(context, [tau])
        context.SetDiscreteState(injector.EvalUniquePeriodicDiscreteUpdate(context))
        (push,) = port.Eval(context)
        assert push.F_Bq_W.translational()[0] == (700.0 if pushing else 0.0), t
    assert injector.start_time(context) == pytest.approx(0.201)  # the tick after tau is reached
    ticks = 0
    for k in range(190, 300):  # count the ticks that push, as the plant's updates see them
        context.SetTime(k * 0.001)
        (push,) = port.Eval(context)
        ticks += push.F_Bq_W.translational()[0] == 700.0
    assert ticks == 50


def _step(injector, context, t):
    """One tick as the diagram runs it: the plant reads the force at t, then the checks at t
    update the injector's state."""
    context.SetTime(t)
    force = injector.GetOutputPort("push_force").Eval(context)[0]
    context.SetDiscreteState(injector.EvalUniquePeriodicDiscreteUpdate(context))
    return force


def test_set_push_changes_only_the_context(plant):
    """One system, many pushes: the push is the Context's parameter, reset with the context."""
    injector = PushInjector(plant, 700.0, AtTime(time=1.0), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    injector.set_push(context, -120.0, 0.2, time=0.5)
    force = injector.GetOutputPort("push_force")
    for t, expected in ((0.49, 0.0), (0.5, -120.0), (0.69, -120.0), (0.7, 0.0), (1.0, 0.0)):
        context.SetTime(t)
        assert force.Eval(context)[0] == expected, t
        (push,) = injector.GetOutputPort("applied_spatial_force").Eval(context)
        assert push.F_Bq_W.translational()[0] == expected, t
    injector.SetDefaultContext(context)  # a reset restores the constructor's push
    context.SetTime(1.0)
    assert force.Eval(context)[0] == 700.0
    with pytest.raises(ValueError, match="time trigger takes time="):
        injector.set_push(context, 1.0, 0.1, tau=0.2)
    with pytest.raises(ValueError, match="push duration must be >= 0"):
        injector.set_push(context, 1.0, -0.1, time=0.2)


def test_set_push_on_a_phase_trigger_sets_its_tau(plant):
    injector = PushInjector(plant, 700.0, AtPhase(tau=0.21), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    injector.set_push(context, 50.0, 0.1, tau=0.5)
    injector.GetInputPort("phase").FixValue(context, [0.4])
    assert _step(injector, context, 0.1) == 0.0
    injector.GetInputPort("phase").FixValue(context, [0.5])
    assert _step(injector, context, 0.2) == 0.0  # latched now, pushing from the next tick
    assert injector.start_time(context) == pytest.approx(0.201)
    assert _step(injector, context, 0.201) == 50.0


def test_on_demand_pushes_once_per_increment_of_the_request_count(plant):
    dt = 1 / 128  # checks on a grid exact in binary: no rounding at a push's end
    injector = PushInjector(plant, 0.0, OnDemand(), duration=0.0, height=0.25, period=dt)
    assert not injector.HasInputPort("phase")
    context = injector.CreateDefaultContext()
    injector.set_push(context, 80.0, 10 * dt)
    assert _step(injector, context, 0.0) == 0.0  # unconnected: no request
    request = injector.GetInputPort("push_request")
    request.FixValue(context, [0.0])
    assert _step(injector, context, 0.1) == 0.0
    request.FixValue(context, [1.0])  # one click
    pushed = [_step(injector, context, 0.25 + dt * k) for k in range(40)]
    # one push of the set impulse (80 N for ten ticks from the tick after the click's check),
    # never twice
    assert pushed[:1] == [0.0] and pushed[1:11] == [80.0] * 10 and pushed[11:] == [0.0] * 29
    assert injector.requests_served(context) == 1 and injector.start_time(context) == 0.25 + dt
    # two clicks, the second during the first push: queued, then back to back
    request.FixValue(context, [3.0])
    pushed = [_step(injector, context, 1.0 + dt * k) for k in range(40)]
    assert pushed[:1] == [0.0] and pushed[1:21] == [80.0] * 20 and pushed[21:] == [0.0] * 19
    assert injector.requests_served(context) == 3
    with pytest.raises(ValueError, match="on_demand trigger takes neither"):
        injector.set_push(context, 1.0, 0.1, time=0.2)


def test_the_diagram_logs_the_applied_force_and_exports_push_request():
    """An on-demand push in the stand scenario: one click, one logged push of the set force."""
    from pydrake.systems.analysis import Simulator

    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import PushConfig, load_scenario

    scenario = load_scenario("diagrams/stand.yaml")
    scenario = dataclasses.replace(scenario, push=PushConfig(trigger=OnDemand()))
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    injector = built.diagram.GetSubsystemByName("push_injector")
    injector.set_push(context, 30.0, 0.02)
    built.diagram.GetInputPort("push_request").FixValue(context, [0.0])
    simulator.AdvanceTo(0.03)
    built.diagram.GetInputPort("push_request").FixValue(context, [1.0])
    simulator.AdvanceTo(0.1)
    log = built.loggers["push_force"].FindLog(context)
    pushed = log.data()[0] != 0.0
    assert set(log.data()[0]) == {0.0, 30.0}
    # one push (one run of samples) of 0.02 s, to within the logger's 1 ms sample
    assert np.count_nonzero(np.diff(pushed.astype(int)) == 1) == 1
    assert abs(pushed.sum() - 20) <= 1
    start = injector.start_time(injector.GetMyContextFromRoot(context))
    assert 0.03 <= start <= 0.031 and log.sample_times()[pushed][0] >= start


def test_a_phase_trigger_on_a_step_fires_once_on_that_step_at_its_phase(plant):
    """AtPhase(tau, step): the phase is reached on every step; only the chosen one pushes, once.

    Three steps of 0.5 s of phase, fed as the task's ports would (tau restarting with the step
    count at each touchdown), then the chosen step's phase reached again on a later step."""
    dt = 1 / 1024  # ticks exact in binary
    injector = PushInjector(plant, 700.0, AtPhase(tau=0.21, step=2), 0.05, 0.24, period=dt)
    context = injector.CreateDefaultContext()
    assert injector.step(context) == 2
    pushing = []  # (step, tau) of every tick that pushes
    t = 0.0
    for step in range(5):
        for k in range(512):
            tau = k * dt
            injector.GetInputPort("phase").FixValue(context, [tau])
            injector.GetInputPort("step").FixValue(context, [float(step)])
            if _step(injector, context, t) != 0.0:
                pushing.append((step, tau))
            t += dt
    assert len(pushing) == round(0.05 / dt)  # one push, its whole duration
    assert {s for s, _ in pushing} == {2}
    first_tau = pushing[0][1]
    # latched at the first tick with tau >= 0.21, pushing from the tick after it
    assert 0.21 + dt <= first_tau < 0.21 + 2 * dt
    assert injector.start_time(context) == pytest.approx(2 * 512 * dt + first_tau)


def test_a_step_needs_the_step_input_and_set_push_can_change_it(plant):
    injector = PushInjector(plant, 700.0, AtPhase(tau=0.2, step=1), duration=0.05, height=0.24)
    context = injector.CreateDefaultContext()
    injector.GetInputPort("phase").FixValue(context, [0.3])
    with pytest.raises(RuntimeError, match="needs its `step` input"):
        injector.EvalUniquePeriodicDiscreteUpdate(context)
    injector.GetInputPort("step").FixValue(context, [1.0])
    injector.set_push(context, 10.0, 0.05, tau=0.2, step=3)  # now step 3: step 1 waits
    assert injector.step(context) == 3
    assert _step(injector, context, 0.1) == 0.0 and np.isnan(injector.start_time(context))
    injector.set_push(context, 10.0, 0.05, tau=0.2)  # no step: any step
    assert injector.step(context) is None
    _step(injector, context, 0.2)
    assert injector.start_time(context) == pytest.approx(0.201)
    with pytest.raises(ValueError, match="integer >= 0"):
        injector.set_push(context, 10.0, 0.05, tau=0.2, step=-1)
    with pytest.raises(ValueError, match="takes no step="):
        timed = PushInjector(plant, 1.0, AtTime(time=1.0), duration=0.05, height=0.24)
        timed.set_push(timed.CreateDefaultContext(), 1.0, 0.05, time=1.0, step=1)


def test_a_scenario_push_on_a_step_is_checked_when_it_loads():
    from drake_biped.scenario import ScenarioError, load_scenario, load_scenario_string

    scenario = load_scenario("diagrams/push_clf_qp.yaml")
    assert (scenario.push.trigger.tau, scenario.push.trigger.step) == (0.21, 5)
    walk = "task: !HumanWalking {}\nmodel: package://drake_biped/amber3_human.urdf\n"
    with pytest.raises(ScenarioError, match="step must be >= 0"):
        load_scenario_string(walk + "push: {force: 1.0, trigger: !AtPhase {tau: 0.2, step: -1}}")
    with pytest.raises(ScenarioError, match="AtPhase needs a task with a phase"):
        load_scenario_string("push: {force: 1.0, trigger: !AtPhase {tau: 0.2, step: 1}}")
