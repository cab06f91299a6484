"""Standing poses: both soles flat on the ground, torso upright, knees bent, COM over the feet."""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from drake_biped.cli import UserInputError
from drake_biped.model_params import LEGS
from drake_biped.plant import SOLE_FRAMES, robot_indices


class PoseError(UserInputError):
    """The requested pose cannot be reached by the legs."""


def _leg_lengths(plant: MultibodyPlant, leg: str) -> tuple[float, float, float]:
    """(hip-knee, knee-ankle, ankle height above the sole) [m] read from the model."""
    knee = plant.GetJointByName(f"{leg}_knee").frame_on_parent()
    ankle = plant.GetJointByName(f"{leg}_ankle").frame_on_parent()
    sole = plant.GetFrameByName(SOLE_FRAMES[leg])
    thigh = float(np.linalg.norm(knee.GetFixedPoseInBodyFrame().translation()))
    shin = float(np.linalg.norm(ankle.GetFixedPoseInBodyFrame().translation()))
    height = float(-sole.GetFixedPoseInBodyFrame().translation()[2])
    return thigh, shin, height


def _leg_angles(hip_xz, ankle_xz, thigh: float, shin: float) -> tuple[float, float, float]:
    """Hip, knee, ankle joint angles that put the ankle at `ankle_xz` with the foot flat.

    Angles turn about -y: a link's planar angle (from hanging straight down, positive forward) is
    the sum of the joint angles above it; the knee bends forward of the hip-ankle line.
    """
    dx, dz = ankle_xz[0] - hip_xz[0], ankle_xz[1] - hip_xz[1]
    reach = math.hypot(dx, dz)
    if not abs(thigh - shin) < reach < thigh + shin:
        raise PoseError(
            f"hip-ankle distance {reach:.3f} m is out of the legs' reach "
            f"({abs(thigh - shin):.3f}, {thigh + shin:.3f}) m: lower or raise hip_height"
        )
    line = math.atan2(dx, -dz)
    spread = math.acos((thigh**2 + reach**2 - shin**2) / (2 * thigh * reach))
    thigh_angle = line + spread
    knee_x = hip_xz[0] + thigh * math.sin(thigh_angle)
    knee_z = hip_xz[1] - thigh * math.cos(thigh_angle)
    shin_angle = math.atan2(ankle_xz[0] - knee_x, -(ankle_xz[1] - knee_z))
    return thigh_angle, shin_angle - thigh_angle, -shin_angle


def standing_pose(
    plant: MultibodyPlant,
    hip_height: float,
    com_ahead_of_ankle: float,
    ankle_x: float = 0.0,
) -> np.ndarray:
    """The positions q of a double-support stance.

    Args:
        plant: an AMBER 3 plant (simulation or control).
        hip_height: the hip joint's height above the ground [m].
        com_ahead_of_ankle: the COM's x ahead of both ankles [m].
        ankle_x: the x of both ankles (side by side) [m].
    """
    idx = robot_indices(plant)
    context = plant.CreateDefaultContext()
    lengths = {leg: _leg_lengths(plant, leg) for leg in LEGS}

    def pose(hip_x: float) -> np.ndarray:
        q = np.zeros(idx.nq)
        q[idx.base_x], q[idx.base_z], q[idx.base_pitch] = hip_x, hip_height, 0.0
        for k, leg in enumerate(LEGS):
            thigh, shin, height = lengths[leg]
            angles = _leg_angles((hip_x, hip_height), (ankle_x, height), thigh, shin)
            for j, angle in enumerate(angles):
                q[idx.joint_q[3 * k + j]] = angle
        return q

    def com_error(hip_x: float) -> float:
        plant.SetPositions(context, pose(hip_x))
        return plant.CalcCenterOfMassPositionInWorld(context)[0] - ankle_x - com_ahead_of_ankle

    # COM x is nearly linear in hip x: a few secant steps converge to well under a micron.
    x0, x1 = ankle_x, ankle_x + 0.05
    e0, e1 = com_error(x0), com_error(x1)
    for _ in range(20):
        if abs(e1) < 1e-9 or e1 == e0:
            break
        x0, x1, e0 = x1, x1 - e1 * (x1 - x0) / (e1 - e0), e1
        e1 = com_error(x1)
    if not abs(e1) <= 1e-6:  # also a NaN input
        raise PoseError(f"no hip position puts the COM {com_ahead_of_ankle} m ahead of the ankles")
    return pose(x1)
