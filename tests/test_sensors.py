"""The loop's sensors against Drake's own computation, fast (the slow tests/test_loop_identity.py
compares them with their earlier versions): the foot wrench about each sole point from the
contact forces shifted by Drake's SpatialForce, with the feet at different x away from the
origin; the COM sensor's position and velocity from the plant's COM Jacobian."""

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_biped.model_params import LEGS
from drake_biped.plant import (
    DEFAULT_MODEL,
    FOOT_BODIES,
    SOLE_FRAMES,
    add_simulation_plant,
    robot_indices,
)
from drake_biped.pose import standing_pose
from drake_biped.systems.com_sensor import CenterOfMassSensor
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor


@pytest.fixture(scope="module")
def feet_apart():
    """2 ms after the robot, unactuated, is set down with its right foot 0.2 m ahead of the left
    (left ankle at x = 0.3 m): both feet in contact at different sole points."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=0.001, contact_model="point", discrete_contact_approximation="lagged"
    )
    plant, _, _ = add_simulation_plant(builder, DEFAULT_MODEL, config)
    sensor = builder.AddSystem(FootWrenchSensor(plant))
    builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("robot_state"))
    diagram = builder.Build()
    left = standing_pose(plant, 0.78, 0.03, ankle_x=0.3)
    right = standing_pose(plant, 0.78, -0.12, ankle_x=0.3)  # its hip 0.2 m further back
    q = left.copy()
    right_leg = list(robot_indices(plant).joint_q[3 * LEGS.index("right") :][:3])
    q[right_leg] = right[right_leg]
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, q)
    plant.get_actuation_input_port().FixValue(plant_context, np.zeros(plant.num_actuators()))
    simulator.AdvanceTo(0.002)
    return plant, sensor, context


def _wrench_from_drake(plant, plant_context):
    """[Fx, Fz, My] per leg: each contact force on a foot shifted to its sole point."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    feet = {int(plant.GetBodyByName(FOOT_BODIES[leg]).index()): k for k, leg in enumerate(LEGS)}
    soles = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
    wrench, others = np.zeros(3 * len(LEGS)), 0
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        f_B = info.contact_force()  # on body B, at the contact point
        for body, f in ((int(info.bodyB_index()), f_B), (int(info.bodyA_index()), -f_B)):
            if body not in feet:
                others += body != int(plant.world_body().index())
                continue
            k = feet[body]
            p_sole = soles[k].CalcPoseInWorld(plant_context).translation()
            F_sole = SpatialForce(np.zeros(3), f).Shift(p_sole - info.contact_point())
            wrench[3 * k : 3 * k + 3] += F_sole.translational()[0], f[2], F_sole.rotational()[1]
    return wrench, others


def test_the_foot_wrench_is_the_contact_forces_about_each_sole_point(feet_apart):
    plant, sensor, context = feet_apart
    plant_context = plant.GetMyContextFromRoot(context)
    soles = [
        plant.GetFrameByName(SOLE_FRAMES[leg]).CalcPoseInWorld(plant_context).translation()[0]
        for leg in LEGS
    ]
    assert soles[0] > 0.25 and soles[1] - soles[0] > 0.15  # away from x = 0, apart
    expected, others = _wrench_from_drake(plant, plant_context)
    assert np.all(expected[1::3] > 1.0)  # both feet carry load
    assert np.all(np.abs(expected[2::3]) > 1e-3)  # the moments are not zero: arms matter
    updated = sensor.EvalUniquePeriodicDiscreteUpdate(sensor.GetMyContextFromRoot(context))
    np.testing.assert_allclose(updated.get_vector(0).value(), expected, rtol=1e-9, atol=1e-9)
    assert updated.get_vector(1).value()[0] == others == 0


@pytest.mark.parametrize("seed", [0, 1])
def test_the_com_sensor_is_the_plants_com_and_its_velocity(seed):
    config = MultibodyPlantConfig(time_step=0.001)
    plant, _, _ = add_simulation_plant(DiagramBuilder(), DEFAULT_MODEL, config)
    sensor = CenterOfMassSensor(plant)
    rng = np.random.default_rng(seed)
    q = standing_pose(plant, 0.78, 0.03) + 0.1 * rng.normal(size=plant.num_positions())
    v = rng.normal(size=plant.num_velocities())
    context = sensor.CreateDefaultContext()
    sensor.GetInputPort("robot_state").FixValue(context, np.concatenate([q, v]))
    plant_context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(plant_context, np.concatenate([q, v]))
    world = plant.world_frame()
    p = plant.CalcCenterOfMassPositionInWorld(plant_context)
    J = plant.CalcJacobianCenterOfMassTranslationalVelocity(
        plant_context, JacobianWrtVariable.kV, world, world
    )
    com_v = J @ v
    assert abs(com_v[2]) > 1e-3  # the vertical velocity is not zero: its slot matters
    com = sensor.GetOutputPort("com").Eval(context)
    np.testing.assert_allclose(com, [p[0], p[2], com_v[0], com_v[2]], rtol=1e-12, atol=1e-12)
    x_state = sensor.GetOutputPort("com_x_state").Eval(context)
    np.testing.assert_array_equal(x_state, com[[0, 2]])
