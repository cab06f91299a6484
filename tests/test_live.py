"""The live app's controls (drake_biped/live/controls.py): a click on a push button gives
exactly one on-demand push of the sliders' impulse through the push injector."""

import dataclasses

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from drake_biped.analysis.records import collect_log
from drake_biped.diagram import build_diagram
from drake_biped.live.controls import (
    FORCE_SLIDER,
    PUSH_BACKWARD,
    PUSH_FORWARD,
    LiveControls,
    PushRequests,
    controller_choices,
    default_push,
    live_scenario,
)
from drake_biped.model_params import AMBER3, AMBER3_HUMAN
from drake_biped.scenario import load_scenario
from drake_biped.tasks.unified_zmp import UnifiedZmpWalking
from drake_biped.tasks.zmp_tracking import ZmpWalking


def _click(meshcat: Meshcat, name: str) -> None:
    """What the browser sends when a button is clicked (a msgpack map)."""
    message = bytes([0x82])
    for text in ("type", "button", "name", name):
        data = text.encode()
        message += bytes([0xA0 | len(data)]) + data
    meshcat._InjectWebsocketMessage(message)


def test_default_push_is_the_chapters_scaled_by_mass():
    assert default_push(AMBER3_HUMAN.total_mass) == pytest.approx((700.0, 0.05))
    force, _ = default_push(AMBER3.total_mass)
    assert force == pytest.approx(700.0 * 28.181 / 79.776, rel=1e-4)  # 247 N


def test_controller_choices_of_a_zmp_walk():
    walk = load_scenario("diagrams/zmp_walking.yaml")
    choices = controller_choices(walk)
    tasks = [type(s.task) for s in choices.values()]
    assert tasks == [ZmpWalking, UnifiedZmpWalking]
    unified = list(choices.values())[1].task
    assert unified.gait == walk.task.gait and unified.mpc.w2 == walk.task.planner.w2
    back = controller_choices(list(choices.values())[1])
    assert list(back.values())[0].task == walk.task  # and back again, unchanged
    assert len(controller_choices(load_scenario("diagrams/stand.yaml"))) == 1


class _Session:
    """The stand scenario with on-demand pushes, its controls on a real Meshcat."""

    def __init__(self, force=60.0, duration=0.05):
        scenario = load_scenario("diagrams/stand.yaml")
        scenario = dataclasses.replace(live_scenario(scenario, force, duration), duration=5.0)
        self.meshcat = Meshcat()
        self.controls = LiveControls(self.meshcat, force, duration, ["only"])
        self.built = build_diagram(scenario)
        self.simulator = Simulator(self.built.diagram)
        self.context = self.simulator.get_mutable_context()
        self.built.set_initial_state(self.context)
        injector = self.built.diagram.GetSubsystemByName("push_injector")
        self.pushes = PushRequests(self.built.diagram, injector)
        self.pushes.attach(self.context)
        self.simulator.Initialize()
        self.period = scenario.controller.period

    def run(self, seconds: float) -> None:
        """As the live loop: poll, request, update, advance in slices of 20 ms."""
        end = self.context.get_time() + seconds
        while self.context.get_time() < end - 1e-9:
            force, duration = self.controls.push_setting()
            for sign in self.controls.poll().pushes:
                self.pushes.request(sign * force, duration)
            self.pushes.update(self.context)
            self.simulator.AdvanceTo(min(self.context.get_time() + 0.02, end))

    def push_force(self) -> tuple[np.ndarray, np.ndarray]:
        b = self.built
        log = collect_log(b.loggers, self.context, b.plant, b.scenario.model, ())
        return log.t, log.extra["push_force"][:, 0]


def _segments(active: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate([[0], active.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def test_one_click_gives_one_push_of_the_set_impulse_never_twice():
    s = _Session(force=60.0, duration=0.05)
    s.meshcat.SetSliderValue(FORCE_SLIDER, 80.0)  # the slider's value is what pushes
    s.run(0.1)
    _click(s.meshcat, PUSH_FORWARD)
    s.run(0.5)  # the push, then long after it: the click must not fire again
    t, fx = s.push_force()
    segments = _segments(fx != 0.0)
    assert len(segments) == 1
    start, stop = segments[0]
    assert np.all(fx[start:stop] == 80.0)
    assert 0.1 <= t[start] <= 0.1 + 0.02 + 2 * s.period  # within the slice after the click
    assert s.pushes.given == [(pytest.approx(t[start], abs=0.021), 80.0, 0.05)]


def test_clicks_back_and_forth_give_one_push_each_never_overlapping():
    s = _Session(force=50.0, duration=0.05)
    s.run(0.05)
    _click(s.meshcat, PUSH_FORWARD)
    _click(s.meshcat, PUSH_BACKWARD)  # in the same slice: queued behind the first
    _click(s.meshcat, PUSH_BACKWARD)
    s.run(0.6)
    _, fx = s.push_force()
    segments = _segments(fx != 0.0)  # apart: a push starts once the one before has ended
    assert [np.sign(fx[a]) for a, _ in segments] == [1.0, -1.0, -1.0]
    assert [abs(fx[a:b]).max() for a, b in segments] == [50.0, 50.0, 50.0]
    assert len(s.pushes.given) == 3


def test_every_click_gives_the_set_impulse():
    s = _Session(force=50.0, duration=0.05)
    for _ in range(3):
        s.run(0.05)
        _click(s.meshcat, PUSH_FORWARD)
        s.run(0.15)
    _, fx = s.push_force()
    segments = _segments(fx != 0.0)
    assert len(segments) == 3
    assert [np.sum(fx[a:b]) * s.period for a, b in segments] == [pytest.approx(2.5)] * 3
