"""A horizontal push on the torso for a given time window."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.framework import LeafSystem


class PushInjector(LeafSystem):
    """Pushes the torso with a constant force along +x while start <= t < start + duration.

    .. pydrake_system::

        name: PushInjector
        output_ports:
        - applied_spatial_force

    - applied_spatial_force: a list of ExternallyAppliedSpatialForce for the plant's
      `applied_spatial_force` input (empty list entries carry zero force outside the window).

    Args:
        plant: the simulation plant (for the torso's body index).
        force: the push [N] along world +x (negative pushes backward).
        start: when the push begins [s].
        duration: how long it lasts [s] (>= 0).
        height: the point of application above the hip, in the torso frame [m].
    """

    def __init__(
        self, plant: MultibodyPlant, force: float, start: float, duration: float, height: float
    ):
        super().__init__()
        if duration < 0:
            raise ValueError(f"a push duration must be >= 0, got {duration}")
        self._force, self._start, self._end = force, start, start + duration
        self._body = plant.GetBodyByName("torso").index()
        self._point = np.array([0.0, 0.0, height])
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
        )

    def _calc(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = self._point
        active = self._start <= context.get_time() < self._end
        fx = self._force if active else 0.0
        push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.array([fx, 0.0, 0.0]))
        output.set_value([push])
