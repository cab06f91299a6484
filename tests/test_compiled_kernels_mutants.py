"""Tests that kill the survivors of the 'kernels' mutation set (tests/mutation/mutants.py,
KERNEL_MUTANTS) of today's compiled kernels. The planar kernel (control/planar_dynamics.py) is
checked here as a PlanarTree built directly on a plant, against that plant's own calls, so a
kernel fault fails here and not only through RobotModel's construction check (which falls back
to Drake's calls with a warning); and on a plant whose actuators have a reflected inertia
(rotor inertia times gear ratio squared, eq. (1)'s D includes it), which the shipped models do
not set."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from drake_biped.control.planar_dynamics import PlanarTree
from drake_biped.model_params import LEGS
from drake_biped.plant import DEFAULT_MODEL, SOLE_FRAMES, make_control_plant

HUMAN = DEFAULT_MODEL.replace("amber3.urdf", "amber3_human.urdf")


def _close(actual, expected, what):
    scale = max(1.0, np.abs(expected).max())
    assert np.abs(actual - expected).max() <= 1e-12 * scale, what


def _states(plant, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, plant.num_positions())
        q[:2] = rng.uniform(-2.0, 2.0, 2)
        yield np.concatenate([q, rng.normal(0.0, 3.0, plant.num_velocities())])


def _check_against_plant(plant, context, seed=11):
    """PlanarTree's terms against the plant's calls at random states, no RobotModel between."""
    frames = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
    tree = PlanarTree(plant, context, frames)
    world, kV = plant.world_frame(), JacobianWrtVariable.kV
    for state in _states(plant, 8, seed):
        M, bias, com, J_com, com_bias, J, Jdv, poses = tree.evaluate(state)
        plant.SetPositionsAndVelocities(context, state)
        _close(M, plant.CalcMassMatrix(context), "M")
        H = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        _close(bias, H, "C v - tau_g")
        _close(com, plant.CalcCenterOfMassPositionInWorld(context)[::2], "com")
        Jc = plant.CalcJacobianCenterOfMassTranslationalVelocity(context, kV, world, world)
        _close(J_com, Jc[::2], "J_com")
        bc = plant.CalcBiasCenterOfMassTranslationalAcceleration(context, kV, world, world)
        _close(com_bias, bc[::2], "Jdot_com v")
        for i, frame in enumerate(frames):
            Js = plant.CalcJacobianSpatialVelocity(context, kV, frame, [0, 0, 0], world, world)
            _close(J[3 * i : 3 * i + 3], Js[[3, 5, 1]], f"J of {frame.name()}")
            a = plant.CalcBiasSpatialAcceleration(context, kV, frame, [0, 0, 0], world, world)
            _close(Jdv[3 * i : 3 * i + 3], np.r_[a.translational()[::2], a.rotational()[1]], "Jdv")
            X = plant.CalcRelativeTransform(context, world, frame)
            _close(poses[i, :2], X.translation()[::2], "sole position")
            R = X.rotation().matrix()  # R_y(-pitch): the pitch turns about -y
            _close(np.array([np.cos(poses[i, 2]), -np.sin(poses[i, 2])]), R[0, ::2], "pitch")


@pytest.mark.parametrize("model", [DEFAULT_MODEL, HUMAN])
def test_a_planar_tree_built_directly_is_the_plants_terms(model):
    plant = make_control_plant(model)
    _check_against_plant(plant, plant.CreateDefaultContext())


def test_the_actuators_reflected_inertia_enters_m_as_drakes_does():
    plant = make_control_plant(DEFAULT_MODEL)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(2)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        actuator.SetRotorInertia(context, float(rng.uniform(1e-5, 1e-4)))
        actuator.SetGearRatio(context, float(rng.uniform(20.0, 100.0)))
    assert (
        min(
            plant.get_joint_actuator(i).calc_reflected_inertia(context)
            for i in plant.GetJointActuatorIndices()
        )
        > 0.0
    )
    _check_against_plant(plant, context)
