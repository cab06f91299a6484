"""Desired joint angles of a walk, for the chapter's Fig. 1 (right): "joint tracking profiles".

The controllers track task-space outputs (COM, torso, swing sole), not joint angles. The joint
angles they ask for are those of the configuration whose outputs equal their desired values while
the supporting soles stay where they are: 9 equations (the tracked outputs plus 3 per supporting
sole) in the 9 coordinates, solved by a few Newton steps from the actual configuration.
"""

from __future__ import annotations

import numpy as np

from drake_biped.controller_io import MODES, TRACKED
from drake_biped.model_params import LEGS
from drake_biped.robot_model import RobotModel

_STANCE_OF_MODE = {code: stance for stance, code in MODES.items()}
_SOLE_SIGNS = np.array([1.0, 1.0, -1.0])  # x, z, pitch (pitch about -y: its rate is -wy)


def _residual_and_jacobian(robot: RobotModel, q, desired, active, stance, soles_fixed, swing):
    snap = robot.evaluate(np.concatenate([q, np.zeros(robot.nv)]))
    rows, values = [], []
    k = len(TRACKED)
    candidates = {
        "com_x": (snap.com[0], snap.J_com[0]),
        "com_z": (snap.com[1], snap.J_com[1]),
        "torso_pitch": (snap.torso_pitch, robot.torso_pitch_jacobian()),
    }
    if swing is not None:
        sole = snap.soles[swing]
        for i, axis in enumerate(("x", "z", "pitch")):
            candidates[f"swing_{axis}"] = (sole.pose[i], _SOLE_SIGNS[i] * sole.J[i])
    for j, name in enumerate(TRACKED[:k]):
        if active[j] and name in candidates:
            y, J = candidates[name]
            values.append(y - desired[j])
            rows.append(J)
    for leg in stance:
        sole = snap.soles[leg]
        values.extend(sole.pose - soles_fixed[leg])
        rows.extend(_SOLE_SIGNS[:, None] * sole.J)
    return np.array(values), np.array(rows)


def desired_configurations(
    robot: RobotModel,
    q: np.ndarray,
    tracking: np.ndarray,
    modes: np.ndarray,
    every: int = 20,
    iterations: int = 4,
) -> tuple[np.ndarray, np.ndarray]:
    """(indices, q_desired): the configuration each `every`-th logged sample asks for.

    Args:
        robot: the controller's model.
        q: (T, nq) logged positions.
        tracking: (T, 3 len(TRACKED)) the controller's `output_tracking` log.
        modes: (T,) the controller's mode log (diagnostics "mode").
        every: subsampling of the log.
        iterations: Newton steps from the actual configuration.
    """
    k = len(TRACKED)
    indices = np.arange(0, len(q), every)
    result = np.empty((len(indices), q.shape[1]))
    for n, i in enumerate(indices):
        stance = _STANCE_OF_MODE[int(modes[i])]
        swing = next((leg for leg in LEGS if leg not in stance), None)
        snap = robot.evaluate(np.concatenate([q[i], np.zeros(robot.nv)]))
        soles_fixed = {leg: snap.soles[leg].pose.copy() for leg in stance}
        qi = q[i].copy()
        desired, active = tracking[i, k : 2 * k], tracking[i, 2 * k :] > 0.5
        for _ in range(iterations):
            r, J = _residual_and_jacobian(robot, qi, desired, active, stance, soles_fixed, swing)
            qi -= np.linalg.lstsq(J, r, rcond=None)[0]  # q_dot = v for this planar model
        result[n] = qi
    return indices, result
