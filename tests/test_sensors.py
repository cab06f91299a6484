"""The loop's sensors against Drake's own computation, fast (the slow tests/test_loop_identity.py
compares them with their earlier versions): the foot wrench about each sole point from the
contact forces shifted by Drake's SpatialForce, with the feet at different x away from the
origin, in point and in hydroelastic contact; the COM sensor's position and velocity from the
plant's COM Jacobian."""

import numpy as np
import pytest
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddRigidHydroelasticProperties,
    Box,
    HalfSpace,
    ProximityProperties,
)
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_biped.model_params import LEGS
from drake_biped.plant import (
    DEFAULT_MODEL,
    FOOT_BODIES,
    SOLE_FRAMES,
    add_simulation_plant,
    make_package_map,
    resolve_model,
    robot_indices,
)
from drake_biped.pose import standing_pose
from drake_biped.systems.com_sensor import CenterOfMassSensor
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor


def _hydroelastic_plant(builder, config):
    """The robot with a compliant hydroelastic pad under each sole on a rigid hydroelastic
    ground (the shipped model has point contact only)."""
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = Parser(plant)
    parser.package_map().AddMap(make_package_map())
    parser.AddModels(str(resolve_model(DEFAULT_MODEL)))
    for leg in LEGS:
        props = ProximityProperties()
        props.AddProperty("material", "coulomb_friction", CoulombFriction(0.8, 0.8))
        AddCompliantHydroelasticProperties(0.01, 1e6, props)
        X_FS = plant.GetFrameByName(SOLE_FRAMES[leg]).GetFixedPoseInBodyFrame()
        pad = X_FS @ RigidTransform([0.03, 0.0, 0.005])  # off the sole point: a moment arm
        foot = plant.GetBodyByName(FOOT_BODIES[leg])
        plant.RegisterCollisionGeometry(foot, pad, Box(0.1, 0.06, 0.02), f"{leg}_pad", props)
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction", CoulombFriction(0.8, 0.8))
    AddRigidHydroelasticProperties(props)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "g", props)
    plant.Finalize()
    return plant, scene_graph


@pytest.fixture(scope="module", params=["point", "hydroelastic"])
def feet_apart(request):
    """2 ms after the robot, unactuated, is set down with its right foot 0.2 m ahead of the left
    (left ankle at x = 0.3 m): both feet in contact at different sole points."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="lagged")
    if request.param == "point":
        config.contact_model = "point"
        plant, scene_graph, _ = add_simulation_plant(builder, DEFAULT_MODEL, config)
    else:
        config.contact_model = "hydroelastic_with_fallback"
        plant, scene_graph = _hydroelastic_plant(builder, config)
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
    results = plant.get_contact_results_output_port().Eval(plant_context)
    if request.param == "hydroelastic":
        assert results.num_hydroelastic_contacts() == 2
    else:
        assert results.num_point_pair_contacts() >= 2
    return plant, scene_graph.model_inspector(), sensor, context


def _wrench_from_drake(plant, inspector, plant_context):
    """[Fx, Fz, My] per leg: each contact force on a foot shifted to its sole point."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    feet = {int(plant.GetBodyByName(FOOT_BODIES[leg]).index()): k for k, leg in enumerate(LEGS)}
    soles = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
    forces = []  # (body, F at the point p)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        F_B = SpatialForce(np.zeros(3), info.contact_force())  # on body B
        p = info.contact_point()
        forces += [(info.bodyB_index(), F_B, p), (info.bodyA_index(), -F_B, p)]
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        bodies = [
            plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
            for g in (surface.id_M(), surface.id_N())
        ]
        p = surface.centroid()
        forces += [(bodies[0], info.F_Ac_W(), p), (bodies[1], -info.F_Ac_W(), p)]
    wrench, others = np.zeros(3 * len(LEGS)), 0
    for body, F, p in forces:
        if int(body) not in feet:
            others += body != plant.world_body().index()
            continue
        k = feet[int(body)]
        p_sole = soles[k].CalcPoseInWorld(plant_context).translation()
        F_sole = F.Shift(p_sole - p)
        wrench[3 * k : 3 * k + 3] += F_sole.translational()[[0, 2]].tolist() + [
            F_sole.rotational()[1]
        ]
    return wrench, others


def test_the_foot_wrench_is_the_contact_forces_about_each_sole_point(feet_apart):
    plant, inspector, sensor, context = feet_apart
    plant_context = plant.GetMyContextFromRoot(context)
    soles = [
        plant.GetFrameByName(SOLE_FRAMES[leg]).CalcPoseInWorld(plant_context).translation()[0]
        for leg in LEGS
    ]
    assert soles[0] > 0.25 and soles[1] - soles[0] > 0.15  # away from x = 0, apart
    expected, others = _wrench_from_drake(plant, inspector, plant_context)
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
