"""Output functions y(q) of relative degree two, their Jacobians, and the stack the CLF-QP tracks.

Each output is y = h(q) with y_dot = J v and y_ddot = J v_dot + Jdot_v; with a desired
trajectory (y_d, y_d_dot, y_d_ddot) the CLF-QP drives the error y - y_d to zero (eq. 4 for the
error). The ZMP half of the chapter ("Setup for Nonlinear CLF-QP") uses COM x, COM z, torso
angle, and in single support the swing foot's x, z and pitch.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_biped.robot_model import RobotModel, RobotSnapshot


@dataclasses.dataclass
class OutputStack:
    """k outputs and their desired trajectories, stacked."""

    names: list[str]
    y: np.ndarray  # (k,)
    J: np.ndarray  # (k, nv)
    Jdot_v: np.ndarray  # (k,)
    y_d: np.ndarray  # (k,)
    y_d_dot: np.ndarray  # (k,)
    y_d_ddot: np.ndarray  # (k,)

    @property
    def num_outputs(self) -> int:
        return len(self.names)

    def eta(self, v: np.ndarray) -> np.ndarray:
        """The output coordinates eta = [y - y_d; y_dot - y_d_dot] of eq. (7)."""
        return np.concatenate([self.y - self.y_d, self.J @ v - self.y_d_dot])


MAX_OUTPUTS = 12  # room for the outputs and the soles' rows (desired_joints.py)


class OutputBuilder:
    """Collects outputs of one snapshot, in order, with their targets."""

    def __init__(self, model: RobotModel, snapshot: RobotSnapshot):
        self._model, self._snap = model, snapshot
        self.names: list[str] = []
        self._y = np.empty(MAX_OUTPUTS)
        self._J = np.empty((MAX_OUTPUTS, model.nv))
        self._Jdv = np.empty(MAX_OUTPUTS)
        self._targets = np.empty((3, MAX_OUTPUTS))  # rows: position, velocity, acceleration

    def _add(self, name, y, J, Jdv, target) -> OutputBuilder:
        k = len(self.names)
        self.names.append(name)
        self._y[k], self._J[k], self._Jdv[k] = y, J, Jdv
        self._targets[:, k] = target
        return self

    def com_x(self, target) -> OutputBuilder:
        s = self._snap
        return self._add("com_x", s.com[0], s.J_com[0], s.com_Jdot_v[0], target)

    def com_z(self, target) -> OutputBuilder:
        s = self._snap
        return self._add("com_z", s.com[1], s.J_com[1], s.com_Jdot_v[1], target)

    def torso_pitch(self, target) -> OutputBuilder:
        J = self._model.torso_pitch_jacobian()
        # The base's planar angle is a coordinate: its Jacobian is constant, Jdot_v = 0.
        return self._add("torso_pitch", self._snap.torso_pitch, J, 0.0, target)

    def sole(self, leg: str, p, v, a) -> OutputBuilder:
        """The sole frame's x, z and pitch of `leg` with targets p, v, a (each [x, z, pitch]);
        the pitch turns about -y, so its rate is -wy."""
        sole = self._snap.soles[leg]
        signs = (1.0, 1.0, -1.0)
        for i, axis in enumerate(("x", "z", "pitch")):
            self._add(
                f"{leg}_sole_{axis}",
                sole.pose[i],
                signs[i] * sole.J[i],
                signs[i] * sole.Jdot_v[i],
                (p[i], v[i], a[i]),
            )
        return self

    def build(self) -> OutputStack:
        k = len(self.names)
        return OutputStack(
            names=self.names,
            y=self._y[:k],
            J=self._J[:k],
            Jdot_v=self._Jdv[:k],
            y_d=self._targets[0, :k],
            y_d_dot=self._targets[1, :k],
            y_d_ddot=self._targets[2, :k],
        )
