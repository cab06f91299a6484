"""What the gait design needs to know about one model file, read from the project's plant."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from drake_biped.model_params import JOINTS, LEGS
from drake_biped.plant import add_simulation_plant, effort_limits, make_control_plant, sole_extent
from drake_biped.pose import _leg_lengths


@dataclasses.dataclass(frozen=True)
class BipedGeometry:
    """Segment lengths, sole extent and limits of one AMBER 3 model (both legs alike)."""

    model: str  # the model file (package URL or path) these were read from
    thigh: float  # hip to knee [m]
    shin: float  # knee to ankle [m]
    ankle_height: float  # ankle above the sole point [m]
    heel: float  # contact geometry behind the sole point [m]
    toe: float  # contact geometry in front of the sole point [m]
    mass: float  # total mass [kg]
    torque_limit: np.ndarray  # (6,) effort limits in JOINT_NAMES order [N m]
    joint_lower: np.ndarray  # (6,) position limits in JOINT_NAMES order [rad]
    joint_upper: np.ndarray  # (6,)

    @property
    def leg_length(self) -> float:
        return self.thigh + self.shin

    def fingerprint(self) -> dict[str, float]:
        """Numbers that tell two models apart (a gait is only valid for its own)."""
        return {
            "mass": round(self.mass, 6),
            "thigh": round(self.thigh, 6),
            "shin": round(self.shin, 6),
            "ankle_height": round(self.ankle_height, 6),
            "heel": round(self.heel, 6),
            "toe": round(self.toe, 6),
        }


def read_geometry(model: str) -> BipedGeometry:
    """Reads `model` through the project's plant builder (sole extent from its collision
    geometry, limits from its joints and actuators)."""
    builder = DiagramBuilder()
    plant, scene_graph, _ = add_simulation_plant(builder, model, MultibodyPlantConfig())
    heel, toe = sole_extent(plant, scene_graph)
    thigh, shin, ankle_height = _leg_lengths(plant, LEGS[0])
    control = make_control_plant(model)
    context = control.CreateDefaultContext()
    joints = [control.GetJointByName(f"{leg}_{j}") for leg in LEGS for j in JOINTS]
    return BipedGeometry(
        model=model,
        thigh=thigh,
        shin=shin,
        ankle_height=ankle_height,
        heel=float(heel),
        toe=float(toe),
        mass=float(control.CalcTotalMass(context)),
        torque_limit=effort_limits(control),
        joint_lower=np.array([j.position_lower_limits()[0] for j in joints]),
        joint_upper=np.array([j.position_upper_limits()[0] for j in joints]),
    )
