"""One plant builder for the simulation and for every controller's internal model.

The simulation gets AMBER 3 plus the ground in a MultibodyPlant connected to a SceneGraph; each
controller gets the same model file parsed into its own plant without geometry, so the two never
disagree about masses, frames or joint order.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, HalfSpace, ProximityProperties
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder

from drake_biped.cli import UserInputError, one_line
from drake_biped.model_params import FRICTION, JOINTS, LEGS

PACKAGE_NAME = "drake_biped"
MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
DEFAULT_MODEL = f"package://{PACKAGE_NAME}/amber3.urdf"

JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{j}" for leg in LEGS for j in JOINTS)
FOOT_BODIES = {leg: f"{leg}_foot" for leg in LEGS}
SOLE_FRAMES = {leg: f"{leg}_sole" for leg in LEGS}


class ModelFileError(UserInputError, FileNotFoundError):
    """The model file named by a scenario does not exist or is not an AMBER 3 model."""


def make_package_map() -> PackageMap:
    package_map = PackageMap()
    package_map.Add(PACKAGE_NAME, str(MODELS_DIR))
    return package_map


def resolve_model(model: str) -> Path:
    """The file behind `model` (a package:// URL or a path); raises ModelFileError if missing."""
    if model.startswith("package://"):
        package, _, relative = model[len("package://") :].partition("/")
        package_map = make_package_map()
        if not package_map.Contains(package):
            raise ModelFileError(
                f"model {model!r}: unknown package {package!r} (known: {PACKAGE_NAME})"
            )
        path = Path(package_map.GetPath(package)) / relative
    else:
        path = Path(model).expanduser()
    if not path.is_file():
        raise ModelFileError(f"model file {model!r} not found (looked for {path})")
    return path


def _parse_robot(plant: MultibodyPlant, model: str) -> ModelInstanceIndex:
    path = resolve_model(model)
    parser = Parser(plant)
    parser.package_map().AddMap(make_package_map())
    try:
        instances = parser.AddModels(str(path))
    except RuntimeError as e:  # Drake's parser reports a malformed file as a RuntimeError
        raise ModelFileError(f"model file {str(path)!r} is not a valid model: {one_line(e)}") from e
    if len(instances) != 1:
        raise ModelFileError(f"model file {str(path)!r} holds {len(instances)} models, not 1")
    (instance,) = instances
    missing = [name for name in JOINT_NAMES if not plant.HasJointNamed(name, instance)] + [
        name for name in SOLE_FRAMES.values() if not plant.HasFrameNamed(name, instance)
    ]
    if missing:
        raise ModelFileError(f"model file {str(path)!r} lacks the AMBER 3 elements {missing}")
    return instance


def ground_material_friction(contact_friction: float | None) -> float:
    """The ground's own friction coefficient for a sole-ground `contact_friction` (None: the
    model's FRICTION): Drake combines two materials' mu_a, mu_b as 2 mu_a mu_b / (mu_a + mu_b),
    and the soles have FRICTION, so the ground gets c FRICTION / (2 FRICTION - c)."""
    if contact_friction is None:
        return FRICTION
    if not 0 < contact_friction < 2 * FRICTION:
        raise ValueError(f"a sole-ground friction must be in (0, {2 * FRICTION:g})")
    return contact_friction * FRICTION / (2 * FRICTION - contact_friction)


def _add_ground(plant: MultibodyPlant, contact_friction: float | None = None) -> None:
    """A half-space for contact and a thin box to see it (Meshcat draws no half-space)."""
    props = ProximityProperties()
    mu = ground_material_friction(contact_friction)
    props.AddProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
    world = plant.world_body()
    plant.RegisterCollisionGeometry(world, RigidTransform(), HalfSpace(), "ground", props)
    plant.RegisterVisualGeometry(
        world,
        RigidTransform([3.0, 0.0, -0.01]),
        Box(10.0, 1.0, 0.02),
        "ground_visual",
        np.array([0.75, 0.78, 0.72, 1.0]),
    )


@dataclasses.dataclass(frozen=True)
class RobotIndices:
    """Where things are in the plant's vectors (never assume an order: look it up here)."""

    base_x: int  # position index of the base x [m]
    base_z: int  # position index of the base z [m]
    base_pitch: int  # position index of the planar base angle [rad] (about -y)
    joint_q: tuple[int, ...]  # position index of each joint in JOINT_NAMES order
    joint_v: tuple[int, ...]  # velocity index of each joint in JOINT_NAMES order
    nq: int
    nv: int
    nu: int


def robot_indices(plant: MultibodyPlant) -> RobotIndices:
    base = plant.GetJointByName("base")
    joints = [plant.GetJointByName(name) for name in JOINT_NAMES]
    # Actuators must come in JOINT_NAMES order: the controllers' u follows it.
    actuated = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices()]
    if tuple(actuated) != JOINT_NAMES:
        raise ModelFileError(f"actuators {actuated} are not in the order {list(JOINT_NAMES)}")
    start = base.position_start()
    return RobotIndices(
        base_x=start,
        base_z=start + 1,
        base_pitch=start + 2,
        joint_q=tuple(j.position_start() for j in joints),
        joint_v=tuple(j.velocity_start() for j in joints),
        nq=plant.num_positions(),
        nv=plant.num_velocities(),
        nu=plant.num_actuators(),
    )


def add_simulation_plant(
    builder: DiagramBuilder,
    model: str,
    plant_config: MultibodyPlantConfig,
    ground_friction: float | None = None,
) -> tuple[MultibodyPlant, object, ModelInstanceIndex]:
    """AMBER 3 and the ground in a plant + scene graph added to `builder` (finalized);
    `ground_friction`: the sole-ground friction (None: the model's)."""
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    instance = _parse_robot(plant, model)
    _add_ground(plant, ground_friction)
    plant.Finalize()
    robot_indices(plant)  # validates the actuator order
    return plant, scene_graph, instance


def make_control_plant(model: str) -> MultibodyPlant:
    """The controller's internal model: the same file, a continuous plant, no geometry."""
    plant = MultibodyPlant(time_step=0.0)
    _parse_robot(plant, model)
    plant.Finalize()
    robot_indices(plant)
    return plant


def effort_limits(plant: MultibodyPlant) -> np.ndarray:
    """The model's torque limit of each actuator in JOINT_NAMES order [N m]."""
    return np.asarray(plant.GetEffortUpperLimits(), dtype=float)


def sole_extent(plant: MultibodyPlant, scene_graph) -> tuple[float, float]:
    """(heel, toe): how far the left sole's contact geometry reaches behind and in front of the
    sole point [m] (both feet are alike); the support polygon of that foot in the plane."""
    inspector = scene_graph.model_inspector()
    foot = plant.GetBodyByName(FOOT_BODIES["left"])
    X_FS = plant.GetFrameByName(SOLE_FRAMES["left"]).GetFixedPoseInBodyFrame()
    xs = []
    for geometry in plant.GetCollisionGeometriesForBody(foot):
        X_FG = inspector.GetPoseInFrame(geometry)
        xs.append((X_FS.inverse() @ X_FG).translation()[0])
    if not xs:
        raise ModelFileError("the foot has no collision geometry")
    return -min(xs), max(xs)
