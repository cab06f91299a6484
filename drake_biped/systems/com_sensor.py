"""The robot's center of mass from a state, with a model of the robot."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

_KV = JacobianWrtVariable.kV


def com_state(plant: MultibodyPlant, plant_context, state: np.ndarray) -> list[float]:
    """[x, z [m], xdot, zdot [m/s]] of the COM at the plant state `state` (q, v), set into
    `plant_context` (one of `plant`'s)."""
    world, nq = plant.world_frame(), plant.num_positions()
    # The COM and its Jacobian depend on q alone: v enters through J v, so a non-finite
    # velocity reading spoils only the COM's velocity.
    plant.SetPositions(plant_context, state[:nq])
    p = plant.CalcCenterOfMassPositionInWorld(plant_context)
    J = plant.CalcJacobianCenterOfMassTranslationalVelocity(plant_context, _KV, world, world)
    v = J @ state[nq:]
    return [p[0], p[2], v[0], v[2]]


def com_states(plant: MultibodyPlant, states: np.ndarray) -> np.ndarray:
    """(T, 4): com_state of each row of `states` (T, nq + nv) with `plant`'s default
    parameters, e.g. the true COM of a run's state log: with no fault, the sensor's `com` output
    at those states, to the bit (the same calls on the same values)."""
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

    The diagram builds it as a robot would: on the controller's model, fed the state the
    controller reads, so the separate planner re-plans from the COM its QP tracks (with a model
    error the plant's true COM is another; the record's `com` is that one, from the state log).

    - robot_state: a state (q, v) of `plant` (the diagram's: the measured state).
    - com_x_state: [x [m], xdot [m/s]], the partial state the LIPM-MPC is fed (chapter: only the
      COM position and velocity of the full model, never its ZMP).
    - com: [x, z [m], xdot, zdot [m/s]].

    Args:
        plant: a plant of the robot.
        plant_context: a context of `plant` whose parameters to use (the controller's, with a
            model error); copied. None: the plant's defaults.
    """

    def __init__(self, plant: MultibodyPlant, plant_context=None):
        super().__init__()
        self._plant = plant
        if plant_context is None:
            self._plant_context = plant.CreateDefaultContext()
        else:
            self._plant_context = plant_context.Clone()
        self._nq = plant.num_positions()
        self._state = self.DeclareVectorInputPort(
            "robot_state", plant.num_positions() + plant.num_velocities()
        )
        self.DeclareVectorOutputPort("com_x_state", 2, self._calc_x_state)
        self.DeclareVectorOutputPort("com", 4, self._calc_com_output)

    def _com(self, context) -> list[float]:
        state = self._state.Eval(context)
        if not np.isfinite(state[: self._nq]).all():  # positions unknown: NaN out
            return [np.nan] * 4
        # (a non-finite velocity gives a non-finite COM velocity: the planner keeps its plan)
        return com_state(self._plant, self._plant_context, state)

    def _calc_x_state(self, context, output):
        x, _, xdot, _ = self._com(context)
        output.SetFromVector([x, xdot])

    def _calc_com_output(self, context, output):
        output.SetFromVector(self._com(context))
