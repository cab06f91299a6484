"""A horizontal push on the torso, triggered at a time or at a phase of the task."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.framework import EventStatus, LeafSystem


class PushInjector(LeafSystem):
    """Pushes the torso with a constant force along +x for `duration` from its trigger.

    .. pydrake_system::

        name: PushInjector
        input_ports:
        - phase (with a phase trigger)
        output_ports:
        - applied_spatial_force

    - phase: the task's phase tau (e.g. the human-inspired rho(theta) of eq. 50); the push
      starts at the first check (every `period`) that finds tau >= trigger.tau.
    - applied_spatial_force: a list of ExternallyAppliedSpatialForce for the plant's
      `applied_spatial_force` input (zero force outside the push).

    Args:
        plant: the simulation plant (for the torso's body index).
        force: the push [N] along world +x (negative pushes backward).
        trigger: scenario.AtTime (`time` [s]) or scenario.AtPhase (`tau`).
        duration: how long it lasts [s] (>= 0).
        height: the point of application above the hip, in the torso frame [m].
        period: how often a phase trigger is checked [s].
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
        if duration < 0:
            raise ValueError(f"a push duration must be >= 0, got {duration}")
        self._force, self._duration = force, duration
        self._body = plant.GetBodyByName("torso").index()
        self._point = np.array([0.0, 0.0, height])
        self._tau = getattr(trigger, "tau", None)
        start = np.nan if self._tau is not None else float(trigger.time)
        self._start = self.DeclareDiscreteState(np.array([start]))  # NaN until triggered
        if self._tau is not None:
            self._phase = self.DeclareVectorInputPort("phase", 1)
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._check_phase)
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
            prerequisites_of_calc={self.time_ticket(), self.xd_ticket()},
        )

    def start_time(self, context) -> float:
        """When the push starts [s] (NaN: not triggered yet)."""
        return context.get_discrete_state(self._start).GetAtIndex(0)

    def _check_phase(self, context, discrete_state) -> EventStatus:
        if np.isnan(self.start_time(context)) and self._phase.Eval(context)[0] >= self._tau:
            discrete_state.get_mutable_vector(self._start).SetAtIndex(0, context.get_time())
        return EventStatus.Succeeded()

    def _calc(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = self._point
        start = self.start_time(context)
        active = start <= context.get_time() < start + self._duration  # False while NaN
        fx = self._force if active else 0.0
        push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.array([fx, 0.0, 0.0]))
        output.set_value([push])
