"""A horizontal push on the torso, triggered at a time, at a phase of the task, or on demand."""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

# The numeric parameter's layout: [force N, duration s, trigger value (time s, tau, unused),
# the step a phase trigger waits for (NaN: any)].
FORCE, DURATION, TRIGGER, STEP = range(4)
# The discrete state's layout: [start of the current push s (NaN: none yet), requests served].
START, SERVED = range(2)


def trigger_kind(trigger) -> str:
    """ "time", "phase" or "on_demand" for scenario.AtTime, AtPhase or OnDemand."""
    if hasattr(trigger, "tau"):
        return "phase"
    if hasattr(trigger, "time"):
        return "time"
    return "on_demand"


class PushInjector(LeafSystem):
    """Pushes the torso with a constant force along +x for `duration` from its trigger.

    .. pydrake_system::

        name: PushInjector
        input_ports:
        - phase (with a phase trigger)
        - step (with a phase trigger)
        - push_request (with an on-demand trigger)
        output_ports:
        - applied_spatial_force
        - push_force

    - phase: the task's phase tau (e.g. the human-inspired rho(theta) of eq. 50); the push
      starts at the tick after the first check (every `period`) that finds tau >= the
      trigger's tau (the plant has read the check's own tick already, so the push keeps its
      whole duration).
    - step: the task's step count (size 1; the human-inspired walk's walking_state `steps`,
      touchdowns since the start). A phase trigger with a step (scenario.AtPhase `step`)
      fires only while this count equals it; without one it is not read (may stay
      unconnected).
    - push_request: a count of requests (size 1; e.g. button clicks of a live app). A push
      starts at the tick after the first check (every `period`) that finds the count above the
      requests served, one push per increment: a count that stays put never pushes again. A
      request that
      arrives during a push is queued: it starts at the first tick after that push ends (a
      jump of the count by k gives k pushes, back to back). Unconnected or unfixed: no request.
    - applied_spatial_force: a list of ExternallyAppliedSpatialForce for the plant's
      `applied_spatial_force` input (zero force outside the push).
    - push_force: [fx], the force applied now [N] along world +x (0 outside the push), for
      the records.

    The push itself lives in the Context, as the numeric parameter [force, duration,
    trigger value, step], so one built diagram serves many pushes: reset the context (which also
    resets the parameter to the constructor's values), then `set_push`, then simulate.
    The kind of trigger (time, phase, on demand) is fixed at construction: it decides the
    ports.

    Args:
        plant: the simulation plant (for the torso's body index).
        force: the default push [N] along world +x (negative pushes backward).
        trigger: scenario.AtTime (`time` [s]), scenario.AtPhase (`tau`, `step`) or
            scenario.OnDemand.
        duration: the default duration [s] (>= 0).
        height: the point of application above the hip, in the torso frame [m].
        period: how often a phase or a request is checked [s].
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        force: float,
        trigger,
        duration: float,
        height: float,
        period: float = 0.001,
    ):
        super().__init__()
        _check_duration(duration)
        self.kind = trigger_kind(trigger)
        value = {"time": getattr(trigger, "time", np.nan), "phase": getattr(trigger, "tau", 0)}
        default = [
            force,
            duration,
            float(value.get(self.kind, np.nan)),
            _step(getattr(trigger, "step", None)),
        ]
        self._params = self.DeclareNumericParameter(BasicVector(np.array(default, dtype=float)))
        self._period = period
        self._body = plant.GetBodyByName("torso").index()
        self._point = np.array([0.0, 0.0, height])
        self._applied: dict[float, list[ExternallyAppliedSpatialForce]] = {}  # per force fx
        self._state = self.DeclareDiscreteState(np.array([np.nan, 0.0]))
        if self.kind == "phase":
            self._phase = self.DeclareVectorInputPort("phase", 1)
            self._step = self.DeclareVectorInputPort("step", 1)
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._check_phase)
        elif self.kind == "on_demand":
            self._request = self.DeclareVectorInputPort("push_request", 1)
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._check_request)
        tickets = {self.time_ticket(), self.xd_ticket(), self.all_parameters_ticket()}
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial,
            prerequisites_of_calc=tickets,
        )
        self.DeclareVectorOutputPort(
            "push_force", 1, self._calc_force, prerequisites_of_calc=tickets
        )

    def set_push(
        self,
        context,
        force: float,
        duration: float,
        time: float | None = None,
        tau: float | None = None,
        step: int | None = None,
    ) -> None:
        """Sets the push in `context` (the root context: the diagram's, or this system's own
        when it stands alone). A time trigger needs `time` [s], a phase trigger `tau` (and
        optionally the `step` it waits for; None: any); an on-demand trigger takes neither
        (requests start it)."""
        _check_duration(duration)
        given = {"time": time, "phase": tau}
        for kind, value in given.items():
            if (value is not None) != (kind == self.kind):
                need = {"time": "time=", "phase": "tau=", "on_demand": "neither time= nor tau="}
                raise ValueError(f"a {self.kind} trigger takes {need[self.kind]}")
        if step is not None and self.kind != "phase":
            raise ValueError(f"a {self.kind} trigger takes no step=")
        own = self.GetMyMutableContextFromRoot(context)
        trigger = given.get(self.kind)
        values = [force, duration, np.nan if trigger is None else float(trigger), _step(step)]
        own.get_mutable_numeric_parameter(0).SetFromVector(np.array(values, dtype=float))

    def push(self, context) -> tuple[float, float, float]:
        """(force [N], duration [s], trigger value) of this system's `context`."""
        p = context.get_numeric_parameter(0).value()
        return float(p[FORCE]), float(p[DURATION]), float(p[TRIGGER])

    def step(self, context) -> int | None:
        """The step a phase trigger waits for in this system's `context` (None: any)."""
        step = context.get_numeric_parameter(0).GetAtIndex(STEP)
        return None if np.isnan(step) else int(step)

    def start_time(self, context) -> float:
        """When the latest push starts [s] (NaN: not triggered yet)."""
        if self.kind == "time":
            return context.get_numeric_parameter(0).GetAtIndex(TRIGGER)
        return context.get_discrete_state(self._state).GetAtIndex(START)

    def requests_served(self, context) -> int:
        """How many on-demand requests have started (or queued into) a push."""
        return int(context.get_discrete_state(self._state).GetAtIndex(SERVED))

    def _check_phase(self, context, discrete_state) -> EventStatus:
        if not math.isnan(self.start_time(context)):
            return EventStatus.Succeeded()  # once: the push has been triggered
        _, _, tau, step = context.get_numeric_parameter(0).value().tolist()
        if not math.isnan(step):
            if not self._step.HasValue(context):
                raise RuntimeError("a phase trigger with a step needs its `step` input")
            if round(self._step.Eval(context)[0]) != int(step):
                return EventStatus.Succeeded()
        if self._phase.Eval(context)[0] >= tau:
            start = self._next_tick(context)
            discrete_state.get_mutable_vector(self._state).SetAtIndex(START, start)
        return EventStatus.Succeeded()

    def _check_request(self, context, discrete_state) -> EventStatus:
        if not self._request.HasValue(context):
            return EventStatus.Succeeded()
        served = self.requests_served(context)
        if self._request.Eval(context)[0] < served + 1:
            return EventStatus.Succeeded()
        start = self.start_time(context)
        if not np.isnan(start) and self._next_tick(context) < start + self.push(context)[1]:
            return EventStatus.Succeeded()  # queued until the active push ends
        state = discrete_state.get_mutable_vector(self._state)
        state.SetAtIndex(START, self._next_tick(context))
        state.SetAtIndex(SERVED, served + 1)
        return EventStatus.Succeeded()

    def _next_tick(self, context) -> float:
        # A push found by a check at t starts at the next tick: the plant's update at t has
        # already read this tick's (zero) force, so starting at t would cost the push a tick.
        return context.get_time() + self._period

    def force_now(self, context) -> float:
        force, duration, trigger, _ = context.get_numeric_parameter(0).value().tolist()
        if self.kind != "time":
            trigger = context.get_discrete_state(self._state).GetAtIndex(START)
        start = trigger - 0.5 * self._period  # half a tick: rounding of t
        active = start <= context.get_time() < start + duration  # False while NaN
        return force if active else 0.0

    def _calc_force(self, context, output):
        output.SetAtIndex(0, self.force_now(context))

    def _calc_spatial(self, context, output):
        fx = self.force_now(context)
        applied = self._applied.get(fx)
        if applied is None:  # built once per force (the plant copies the value it reads)
            push = ExternallyAppliedSpatialForce()
            push.body_index = self._body
            push.p_BoBq_B = self._point
            push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.array([fx, 0.0, 0.0]))
            applied = self._applied[fx] = [push]
        output.set_value(applied)


def _step(step: int | None) -> float:
    """The parameter's entry for the step a phase trigger waits for (NaN: any)."""
    if step is None:
        return np.nan
    if not step >= 0 or int(step) != step:
        raise ValueError(f"a push's step must be an integer >= 0, got {step}")
    return float(step)


def _check_duration(duration: float) -> None:
    if not duration >= 0:
        raise ValueError(f"a push duration must be >= 0, got {duration}")
