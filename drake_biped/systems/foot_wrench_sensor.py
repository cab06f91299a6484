"""Measured ground reaction wrench of each foot, from the plant's ContactResults."""

import functools
import math

from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import BodyIndex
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
    - foot_wrench: [Fx, Fz, My] of the left then the right foot [N, N, N m] (My NaN without
      `moments`).
    - other_contacts: the number of contacts on bodies other than the feet.

    Both are sampled every `period` and held (one tick old when the controller reads them).

    Args:
        plant: the simulation plant (finalized); the sensor keeps its own context of it.
        period: the sampling period [s] (the control period).
        moments: False leaves My NaN and skips what only it needs (the contact points and the
            sole points: 13 % of the update alone in single support, 35 % in double), for a
            run that reads Fx and Fz alone (the controllers read Fz; the diagram sets it when
            `foot_wrench` is not logged).
    """

    def __init__(self, plant: MultibodyPlant, period: float = 0.001, moments: bool = True):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._moments = moments
        self._foot_index = {
            int(plant.GetBodyByName(FOOT_BODIES[leg]).index()): k for k, leg in enumerate(LEGS)
        }
        self._soles = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
        self._world_index = int(plant.world_body().index())
        # A hydroelastic surface names its two geometries (GeometryId), not their frames.
        self._geometry_body = {
            geometry: int(body.index())
            for body in (plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies()))
            for geometry in plant.GetCollisionGeometriesForBody(body)
        }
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

    def _hydroelastic_forces(self, results: ContactResults):
        """Yields (body index, Fx, Fz, x, z, My) of every hydroelastic contact force on a body:
        the force [N] at the surface's centroid (x, z) [m] in world, plus a moment My [N m]."""
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            F_A = info.F_Ac_W()  # on body A at the centroid
            fx, _, fz = F_A.translational().tolist()
            my = F_A.rotational()[1]
            cx, _, cz = surface.centroid().tolist()
            yield self._geometry_body[surface.id_M()], fx, fz, cx, cz, my
            yield self._geometry_body[surface.id_N()], -fx, -fz, cx, cz, -my

    def _forces(self, results: ContactResults):
        """Yields (body index, Fx, Fz, x, z, My) of every contact force on a body: the force
        [N] at the point (x, z) [m] in world (without moments: 0, 0), plus a moment My [N m]
        (hydroelastic)."""
        moments = self._moments
        px = pz = 0.0
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            fx, _, fz = info.contact_force().tolist()  # on body B
            if moments:
                px, _, pz = info.contact_point().tolist()
            yield int(info.bodyB_index()), fx, fz, px, pz, 0.0
            yield int(info.bodyA_index()), -fx, -fz, px, pz, 0.0
        if results.num_hydroelastic_contacts():
            yield from self._hydroelastic_forces(results)

    def measure(self, results: ContactResults, state) -> tuple[list[float], int]:
        """(foot_wrench's entries, other_contacts) of `results`; `state()` gives the plant's
        state (q, v) for the sole points, called at most once (only with `moments`). The
        update's work, for a system that would measure inside its own update (a single
        Python system per tick: diagrams/studies/loop_floor.py)."""
        # Python floats throughout (numpy scalars and small arrays cost a microsecond an
        # operation): the same IEEE operations in the same order as numpy's, so the same bits.
        wrench = [0.0] * (3 * len(LEGS))
        moments = self._moments
        if not moments:
            wrench[2::3] = [math.nan] * len(LEGS)
        others = 0
        feet, world = self._foot_index, self._world_index
        soles = [None] * len(LEGS)  # (x, z) of a sole point in world: on its foot's first contact
        kinematics = False  # the sensor's plant context set to the state
        for body, fx, fz, x, z, my in self._forces(results):
            k = feet.get(body)
            if k is None:
                others += body != world
                continue
            wrench[3 * k] += fx
            wrench[3 * k + 1] += fz
            if not moments:
                continue
            sole = soles[k]
            if sole is None:
                if not kinematics:
                    self._plant.SetPositionsAndVelocities(self._plant_context, state())
                    kinematics = True
                pose = self._soles[k].CalcPoseInWorld(self._plant_context)
                x_s, _, z_s = pose.translation().tolist()
                sole = soles[k] = (x_s, z_s)
            moment_y = (z - sole[1]) * fx - (x - sole[0]) * fz  # about the sole point
            if my:
                moment_y += my
            wrench[3 * k + 2] += moment_y
        return wrench, others

    def _update(self, context, discrete_state):
        # (the contact results through EvalAbstract: half a microsecond less than Eval)
        results = self._contacts.EvalAbstract(context).get_value()
        wrench, others = self.measure(results, functools.partial(self._state.Eval, context))
        discrete_state.set_value(self._wrench, wrench)  # (one call: a microsecond less each)
        discrete_state.get_mutable_vector(self._other).SetAtIndex(0, float(others))
