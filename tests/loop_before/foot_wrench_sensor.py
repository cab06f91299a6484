# Frozen: drake_biped/systems/ as of commit 125c078 (tests/test_loop_identity.py).
"""Measured ground reaction wrench of each foot, from the plant's ContactResults."""

import numpy as np
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import LeafSystem

from drake_biped.model_params import LEGS
from drake_biped.plant import FOOT_BODIES, SOLE_FRAMES

# Layout of `foot_wrench`: for each leg in LEGS, (Fx, Fz, My) about its sole point.
WRENCH_FIELDS = ("Fx", "Fz", "My")


class FootWrenchSensor(LeafSystem):
    """Sums the contact forces on each foot into one wrench about its sole point, in world.

    The moment My is about +y through the sole point below the ankle, so the foot's center of
    pressure (its ZMP) is at x_sole - My / Fz (eq. 21). Contacts on any body but the feet are
    counted: the run records call that a fall.

    .. pydrake_system::

        name: FootWrenchSensor
        input_ports:
        - contact_results
        - robot_state
        output_ports:
        - foot_wrench
        - other_contacts

    - contact_results: the simulation plant's ContactResults.
    - robot_state: the plant's state (q, v), for the sole positions.
    - foot_wrench: [Fx, Fz, My] of the left then the right foot [N, N, N m].
    - other_contacts: the number of contacts on bodies other than the feet.

    Both are sampled every `period` and held (one tick old when the controller reads them).

    Args:
        plant: the simulation plant (finalized); the sensor keeps its own context of it.
        period: the sampling period [s] (the control period).
    """

    def __init__(self, plant: MultibodyPlant, period: float = 0.001):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._foot_index = {
            int(plant.GetBodyByName(FOOT_BODIES[leg]).index()): k for k, leg in enumerate(LEGS)
        }
        self._soles = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
        self._world_index = int(plant.world_body().index())
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        self._state = self.DeclareVectorInputPort(
            "robot_state", plant.num_positions() + plant.num_velocities()
        )
        # Sample and hold at the control period: measured once per tick, read by the controller
        # and the loggers from the state (computing it per reader cost a second pass a step).
        self._wrench = self.DeclareDiscreteState(3 * len(LEGS))
        self._other = self.DeclareDiscreteState(1)
        self.DeclareStateOutputPort("foot_wrench", self._wrench)
        self.DeclareStateOutputPort("other_contacts", self._other)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _forces(self, context):
        """Yields (body index, application point, force on that body) of every contact."""
        results: ContactResults = self._contacts.Eval(context)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            f = info.contact_force()  # on body B
            p = info.contact_point()
            yield int(info.bodyB_index()), p, f
            yield int(info.bodyA_index()), p, -f
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            F_A = info.F_Ac_W()  # on body A at the centroid
            c = surface.centroid()
            body_a = self._plant.GetBodyFromFrameId(surface.id_M())
            body_b = self._plant.GetBodyFromFrameId(surface.id_N())
            # A spatial force at the centroid: carry its moment along via an equivalent point.
            yield int(body_a.index()), c, F_A.translational(), F_A.rotational()
            yield int(body_b.index()), c, -F_A.translational(), -F_A.rotational()

    def _update(self, context, discrete_state):
        self._plant.SetPositionsAndVelocities(self._plant_context, self._state.Eval(context))
        ctx = self._plant_context
        sole_x = [frame.CalcPoseInWorld(ctx).translation() for frame in self._soles]
        wrench = np.zeros(3 * len(LEGS))
        others = 0
        for item in self._forces(context):
            body, p, f = item[:3]
            k = self._foot_index.get(body)
            if k is None:
                others += body != self._world_index
                continue
            r = p - sole_x[k]
            moment_y = r[2] * f[0] - r[0] * f[2]
            if len(item) == 4:
                moment_y += item[3][1]
            wrench[3 * k : 3 * k + 3] += (f[0], f[2], moment_y)
        discrete_state.get_mutable_vector(self._wrench).SetFromVector(wrench)
        discrete_state.get_mutable_vector(self._other).SetFromVector([float(others)])
