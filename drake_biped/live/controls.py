"""The live app's controls: Meshcat buttons and sliders, and the pushes they request.

A click on "Push forward"/"Push backward" becomes one on-demand push of the push injector
(systems/push_injector.py, trigger `!OnDemand`): `PushRequests` sets the push (force and
duration from the sliders) in the Context and raises the diagram's `push_request` count by
one. It waits for the injector to be idle before it does, so a push acting is never changed
and each click gives exactly one push.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.geometry import Meshcat

from drake_biped.model_params import AMBER3_HUMAN
from drake_biped.scenario import OnDemand, PushConfig, Scenario
from drake_biped.tasks.unified_zmp import UnifiedZmpWalking
from drake_biped.tasks.zmp_tracking import LipmConfig, PlannerConfig, ZmpWalking

# The chapter's push on the human-scale model (set B): 700 N for 0.05 s.
CHAPTER_PUSH_FORCE = 700.0  # [N]
CHAPTER_PUSH_DURATION = 0.05  # [s]

PUSH_FORWARD, PUSH_BACKWARD = "Push forward", "Push backward"
PAUSE, RESET = "Pause / resume", "Reset"
FORCE_SLIDER, DURATION_SLIDER = "Push force [N]", "Push duration [s]"
CONTROLLER_PREFIX = "Controller: "


def default_push(total_mass: float) -> tuple[float, float]:
    """(force [N], duration [s]): the chapter's 700 N x 0.05 s, its force scaled by the model's
    mass against set B's (79.776 kg): 247 N on set A (28.181 kg), 700 N on set B."""
    return CHAPTER_PUSH_FORCE * total_mass / AMBER3_HUMAN.total_mass, CHAPTER_PUSH_DURATION


def live_scenario(scenario: Scenario, force: float, duration: float) -> Scenario:
    """`scenario` with an on-demand push (the buttons) of `force` for `duration`."""
    push = PushConfig(
        force=force, trigger=OnDemand(), duration=duration, height=scenario.push.height
    )
    return dataclasses.replace(scenario, push=push)


def _fields(config, cls) -> dict:
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in dataclasses.asdict(config).items() if k in names}


def controller_choices(scenario: Scenario) -> dict[str, Scenario]:
    """The controllers the scenario's walk can run with, by label: a ZMP walk runs with the
    separate LIPM-MPC + CLF-QP or with the unified QP of eq. 37 (same gait, same MPC problem,
    same contact switching; the planner's solver and period apply to the separate one only).
    Other tasks: the scenario's own controller alone."""
    task = scenario.task
    if isinstance(task, ZmpWalking):
        mpc = LipmConfig(**_fields(task.planner, LipmConfig))
        other = UnifiedZmpWalking(gait=task.gait, mpc=mpc, switching=task.switching)
        separate, unified = scenario, dataclasses.replace(scenario, task=other)
    elif isinstance(task, UnifiedZmpWalking):
        planner = PlannerConfig(**_fields(task.mpc, PlannerConfig))
        other = ZmpWalking(gait=task.gait, planner=planner, switching=task.switching)
        separate, unified = dataclasses.replace(scenario, task=other), scenario
    else:
        return {type(task).__name__: scenario}
    return {"ZMP separate (MPC + CLF-QP)": separate, "ZMP unified (eq. 37)": unified}


@dataclasses.dataclass
class ControlEvents:
    """What the user did since the last poll."""

    pushes: list[int]  # one +1 (forward) or -1 (backward) per click
    pause_toggles: int = 0
    reset: bool = False
    controller: str | None = None  # a controller's label, when one was picked


class LiveControls:
    """The Meshcat control panel: push buttons, force and duration sliders, pause, reset and
    one button per controller; `poll` turns new clicks into ControlEvents."""

    def __init__(self, meshcat: Meshcat, force: float, duration: float, controllers: list[str]):
        self.meshcat = meshcat
        self._buttons = [PUSH_FORWARD, PUSH_BACKWARD, PAUSE, RESET]
        if len(controllers) > 1:
            self._buttons += [CONTROLLER_PREFIX + name for name in controllers]
        for name in self._buttons:
            meshcat.AddButton(name)
        span = max(abs(force), 1.0)
        meshcat.AddSlider(FORCE_SLIDER, 0.0, round(4.0 * span), 0.1, abs(force))  # 0.1 N steps
        meshcat.AddSlider(DURATION_SLIDER, 0.01, 0.5, 0.01, duration)
        self._seen = {name: 0 for name in self._buttons}

    def push_setting(self) -> tuple[float, float]:
        """(force [N] >= 0, duration [s]) of the sliders."""
        return (
            self.meshcat.GetSliderValue(FORCE_SLIDER),
            self.meshcat.GetSliderValue(DURATION_SLIDER),
        )

    def _new_clicks(self, name: str) -> int:
        clicks = self.meshcat.GetButtonClicks(name)
        new, self._seen[name] = clicks - self._seen[name], clicks
        return new

    def poll(self) -> ControlEvents:
        events = ControlEvents(
            pushes=[1] * self._new_clicks(PUSH_FORWARD) + [-1] * self._new_clicks(PUSH_BACKWARD),
            pause_toggles=self._new_clicks(PAUSE),
            reset=self._new_clicks(RESET) > 0,
        )
        for name in self._buttons:
            if name.startswith(CONTROLLER_PREFIX) and self._new_clicks(name) > 0:
                events.controller = name[len(CONTROLLER_PREFIX) :]
        return events

    def close(self) -> None:
        self.meshcat.DeleteAddedControls()


class PushRequests:
    """Pushes requested by clicks, handed to the diagram's push injector one at a time.

    `request` queues a push; `update` (call it between simulation steps) starts the next queued
    one when the injector is idle: it sets the push (`PushInjector.set_push`) and raises the
    `push_request` count by one (FixValue on the diagram's input), so the injector starts it at
    its next check. `given` lists every push handed over: (time requested [s], force [N],
    duration [s]).
    """

    def __init__(self, diagram, injector):
        self._diagram, self._injector = diagram, injector
        self._port = diagram.GetInputPort("push_request")
        self._count = 0
        self._queue: list[tuple[float, float]] = []
        self.given: list[tuple[float, float, float]] = []

    def attach(self, context) -> None:
        """Fixes the request count (0 requests) in a fresh diagram context."""
        self._count = 0
        self._port.FixValue(context, np.array([0.0]))

    def request(self, force: float, duration: float) -> None:
        self._queue.append((force, duration))

    def pending(self) -> int:
        return len(self._queue)

    def idle(self, context) -> bool:
        """No push acting and none requested but not started."""
        own = self._injector.GetMyContextFromRoot(context)
        force, duration, _ = self._injector.push(own)
        start, t = self._injector.start_time(own), context.get_time()
        acting = start <= t < start + duration  # False while NaN
        return self._injector.requests_served(own) >= self._count and not acting

    def update(self, context) -> None:
        if not self._queue or not self.idle(context):
            return
        force, duration = self._queue.pop(0)
        self._injector.set_push(context, force, duration)
        self._count += 1
        self._port.FixValue(context, np.array([float(self._count)]))
        self.given.append((context.get_time(), force, duration))

    def log_array(self) -> np.ndarray:
        """(k, 3): the pushes given, [time requested s, force N, duration s]."""
        return np.array(self.given, dtype=float).reshape(-1, 3)
