"""The robot's center of mass from the plant's state."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

_KV = JacobianWrtVariable.kV


def com_state(plant: MultibodyPlant, plant_context, state: np.ndarray) -> list[float]:
    """[x, z [m], xdot, zdot [m/s]] of the COM at the plant state `state` (q, v), set into
    `plant_context` (one of `plant`'s)."""
    world = plant.world_frame()
    plant.SetPositionsAndVelocities(plant_context, state)
    p = plant.CalcCenterOfMassPositionInWorld(plant_context)
    J = plant.CalcJacobianCenterOfMassTranslationalVelocity(plant_context, _KV, world, world)
    v = J @ state[plant.num_positions() :]
    return [p[0], p[2], v[0], v[2]]


def com_states(plant: MultibodyPlant, states: np.ndarray) -> np.ndarray:
    """(T, 4): com_state of each row of `states` (T, nq + nv), e.g. a run's state log: the
    sensor's `com` output at those states, to the bit (the same calls on the same values)."""
    context = plant.CreateDefaultContext()
    com = np.empty((len(states), 4))
    for k, state in enumerate(states):
        com[k] = com_state(plant, context, np.ascontiguousarray(state))
    return com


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
    - com: [x, z [m], xdot, zdot [m/s]] (not logged in the loop: records.collect_log computes
      it from the state log, com_states).

    Args:
        plant: a plant of the robot (the sensor keeps its own context of it).
    """

    def __init__(self, plant: MultibodyPlant):
        super().__init__()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._state = self.DeclareVectorInputPort(
            "robot_state", plant.num_positions() + plant.num_velocities()
        )
        self.DeclareVectorOutputPort("com_x_state", 2, self._calc_x_state)
        self.DeclareVectorOutputPort("com", 4, self._calc_com_output)

    def _com(self, context) -> list[float]:
        return com_state(self._plant, self._plant_context, self._state.Eval(context))

    def _calc_x_state(self, context, output):
        x, _, xdot, _ = self._com(context)
        output.SetFromVector([x, xdot])

    def _calc_com_output(self, context, output):
        output.SetFromVector(self._com(context))
