"""Desired joint angles of a walk, for the chapter's Fig. 1 (right): "joint tracking profiles".

The controllers track task-space outputs (COM, torso, swing sole), not joint angles. The joint
angles they ask for are those of the configuration whose outputs equal their desired values while
the supporting soles stay where they are: 9 equations (the tracked outputs plus 3 per supporting
sole) in the 9 coordinates, solved by a few Newton steps from the actual configuration.
"""

from __future__ import annotations

import numpy as np

from drake_biped.control.controller_io import MODES
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.model_params import LEGS

_STANCE_OF_MODE = {code: stance for stance, code in MODES.items()}


SWING = ("swing_x", "swing_z", "swing_pitch")


def _residual_and_jacobian(robot: RobotModel, q, desired, active, stance, soles_fixed, swing):
    """(y - y_d, J) of the tracked outputs and the supporting soles at configuration q;
    desired, active: by tracked name."""
    snap = robot.evaluate(np.concatenate([q, np.zeros(robot.nv)]))
    builder = OutputBuilder(robot, snap)
    at_rest = np.zeros(3)
    for name in ("com_x", "com_z", "torso_pitch"):
        if active.get(name, False):
            getattr(builder, name)((desired[name], 0.0, 0.0))
    if swing is not None and active.get("swing_x", False):
        builder.sole(swing, [desired[n] for n in SWING], at_rest, at_rest)
    for leg in stance:
        builder.sole(leg, soles_fixed[leg], at_rest, at_rest)
    outputs = builder.build()
    return outputs.y - outputs.y_d, outputs.J


def desired_configurations(
    robot: RobotModel,
    q: np.ndarray,
    tracking: np.ndarray,
    tracked: tuple[str, ...],
    modes: np.ndarray,
    every: int = 20,
    iterations: int = 4,
) -> tuple[np.ndarray, np.ndarray]:
    """(indices, q_desired): the configuration each `every`-th logged sample asks for.

    Args:
        robot: the controller's model.
        q: (T, nq) logged positions.
        tracking: (T, 3 len(tracked)) the controller's `output_tracking` log.
        tracked: the names of its outputs (the log's).
        modes: (T,) the controller's mode log (diagnostics "mode").
        every: subsampling of the log.
        iterations: Newton steps from the actual configuration.
    """
    k = len(tracked)
    indices = np.arange(0, len(q), every)
    result = np.empty((len(indices), q.shape[1]))
    for n, i in enumerate(indices):
        stance = _STANCE_OF_MODE[int(modes[i])]
        swing = next((leg for leg in LEGS if leg not in stance), None)
        snap = robot.evaluate(np.concatenate([q[i], np.zeros(robot.nv)]))
        soles_fixed = {leg: snap.soles[leg].pose.copy() for leg in stance}
        qi = q[i].copy()
        desired = dict(zip(tracked, tracking[i, k : 2 * k], strict=True))
        active = dict(zip(tracked, tracking[i, 2 * k :] > 0.5, strict=True))
        for _ in range(iterations):
            r, J = _residual_and_jacobian(robot, qi, desired, active, stance, soles_fixed, swing)
            qi -= np.linalg.lstsq(J, r, rcond=None)[0]  # q_dot = v for this planar model
        result[n] = qi
    return indices, result
