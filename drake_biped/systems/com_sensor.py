"""The robot's center of mass from the plant's state."""

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

_KV = JacobianWrtVariable.kV


class CenterOfMassSensor(LeafSystem):
    """Measures the COM position and velocity in the sagittal plane.

    .. pydrake_system::

        name: CenterOfMassSensor
        input_ports:
        - robot_state
        output_ports:
        - com_x_state
        - com

    - robot_state: the plant's state (q, v).
    - com_x_state: [x [m], xdot [m/s]], the partial state the LIPM-MPC is fed (chapter: only the
      COM position and velocity of the full model, never its ZMP).
    - com: [x, z [m], xdot, zdot [m/s]].

    Args:
        plant: a plant of the robot (the sensor keeps its own context of it).
    """

    def __init__(self, plant: MultibodyPlant):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self._nq = plant.num_positions()
        self._state = self.DeclareVectorInputPort(
            "robot_state", plant.num_positions() + plant.num_velocities()
        )
        self.DeclareVectorOutputPort("com_x_state", 2, self._calc_x_state)
        self.DeclareVectorOutputPort("com", 4, self._calc_com_output)

    def _com(self, context) -> list[float]:
        plant, ctx, world = self._plant, self._plant_context, self._world
        state = self._state.Eval(context)
        plant.SetPositionsAndVelocities(ctx, state)
        p = plant.CalcCenterOfMassPositionInWorld(ctx)
        J = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, _KV, world, world)
        v = J @ state[self._nq :]
        return [p[0], p[2], v[0], v[2]]

    def _calc_x_state(self, context, output):
        x, _, xdot, _ = self._com(context)
        output.SetFromVector([x, xdot])

    def _calc_com_output(self, context, output):
        output.SetFromVector(self._com(context))
