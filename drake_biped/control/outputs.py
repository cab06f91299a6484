"""Outputs as error coordinates: what the CLF-QP tracks, with Jacobians and biases.

Every output is carried as its error e = y - y_d and the Jacobian and bias of its highest
derivative, the one the torques reach (eqs. 4-5):

    relative degree two (y2 = h(q)):         e2_ddot = J_e v_dot + bias_e
    relative degree one (y1 = h(q, v)):      e1_dot  = J_e v_dot + bias_e

so that the QP needs only (eta, J_e, bias_e) whatever the target depends on:

- a target in time, y_d(t) (the ZMP half): J_e = J, bias_e = Jdot_v - y_d_ddot;
- a target in a state-based phase tau(q) (eq. 50, y_d(rho(theta))): e = y(q) - y_d(tau(q)),
  J_e = J - y_d'(tau) J_tau, bias_e = Jdot_v - y_d''(tau) (J_tau v)^2 - y_d'(tau) Jdot_tau_v
  (`phase_error`).

The ZMP half (chapter "Setup for Nonlinear CLF-QP") tracks COM x, COM z, the torso angle, and
in single support the swing foot's x, z and pitch, all of relative degree two in time.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_biped.control import tick_kernels
from drake_biped.control.robot_model import RobotModel, RobotSnapshot
from drake_biped.model_params import LEGS


@dataclasses.dataclass
class OutputStack:
    """k1 relative-degree-one then k2 relative-degree-two outputs in error coordinates.

    Attributes:
        names: the outputs' names, relative degree one first.
        num_rd1: k1.
        y, y_d: actual and desired values (k,), for the records.
        eta: the output coordinates [e1; e2; e2_dot] of eq. (7), (k1 + 2 k2,).
        J: (k, nv) and bias (k,): [e1_dot; e2_ddot] = J v_dot + bias.
    """

    names: list[str]
    num_rd1: int
    y: np.ndarray
    y_d: np.ndarray
    eta: np.ndarray
    J: np.ndarray
    bias: np.ndarray

    @property
    def num_outputs(self) -> int:
        """k2, the number of relative-degree-two outputs (a ResClf's `num_outputs`)."""
        return len(self.names) - self.num_rd1


@dataclasses.dataclass(slots=True)  # not frozen: a frozen dataclass's __init__ costs per tick
class Phase:
    """A state-based phase variable tau(q) at one state: its value, Jacobian row and bias
    (tau_dot = J v, tau_ddot = J v_dot + Jdot_v), e.g. the normalized hip position of eq. 50."""

    tau: float
    J: np.ndarray  # (nv,)
    Jdot_v: float


def phase_error(y, J, Jdot_v, v, phase: Phase, target) -> tuple[float, float, np.ndarray, float]:
    """(e, e_dot, J_e, bias_e) of y(q) - y_d(tau(q)) for target = (y_d, dy_d/dtau, d2y_d/dtau2)
    at phase.tau (see the module docstring)."""
    y_d, dy, ddy = target
    J_e = J - dy * phase.J
    tau_dot = float(phase.J @ v)
    bias = Jdot_v - ddy * tau_dot**2 - dy * phase.Jdot_v
    return float(y - y_d), float(J_e @ v), J_e, float(bias)


MAX_OUTPUTS = 12  # room for the outputs and the soles' rows (desired_joints.py)
_SOLE_SIGNS = np.array([1.0, 1.0, -1.0])  # x, z, pitch (about -y: its rate is -wy)
_COM_NAMES = ("com_x", "com_z")
_SOLE_NAMES = {leg: tuple(f"{leg}_sole_{axis}" for axis in ("x", "z", "pitch")) for leg in LEGS}
_NO_SOLE = (np.zeros(3), np.zeros(3), np.zeros(3))
_NO_TARGET = (0.0, 0.0, 0.0)


class OutputBuilder:
    """Collects outputs of one snapshot, with their targets, into an OutputStack.

    Rows are kept in the order they are added, in arrays the stack then views (no copies when
    the relative-degree-one outputs come first, as every task adds them; else `build` moves
    them first). A task keeps one builder and `reset`s it every tick: its arrays are reused, so
    a stack it built (and `com_torso_sole`'s) is valid only until the task's next reset (the
    next tick); copy what must outlive the tick.

    `com_torso_sole` builds the ZMP half's stack (and the stand's) in one compiled call."""

    def __init__(self, model: RobotModel, snapshot: RobotSnapshot | None = None):
        self._model, self._snap = model, snapshot
        self._names: list[str] = []
        self._rd1: list[int] = []  # the rows of relative degree one
        # y, y_d, eta = [e (every row); e2_dot (the relative-degree-two rows)] (filled by
        # `build`), rate (e2_dot = J_e v - rate: the targets' rates, 0 for a phase target, J_e
        # holds it), J, bias and the torso's row: views of one array, com_torso_sole's argument
        arrays = tick_kernels.output_workspace(MAX_OUTPUTS, model.torso_pitch_jacobian())
        self._work, self._y, self._y_d, self._eta, self._rate, self._J, self._bias = arrays[:7]
        self._torso_J = arrays[7]
        # com_torso_sole's stacks, per (with COM x, swing leg or None), viewing the arrays above
        self._standard = {
            (x, leg): self._view(
                list(_COM_NAMES[1 - x :] + ("torso_pitch",) + _SOLE_NAMES.get(leg, ())), 0
            )
            for x in (True, False)
            for leg in (None, *LEGS)
        }

    @property
    def workspace(self) -> np.ndarray:
        """The one array the builder's arrays view (tick_kernels.output_workspace's layout),
        what a compiled plan fills (tick_kernels.stand_plan, walk_plan)."""
        return self._work

    def standard_stack(self, with_com_x: bool, leg: str | None) -> OutputStack:
        """The stack `com_torso_sole` returns for (with a COM x target, the swing leg or None):
        views of `workspace`, for a compiled plan that fills it (the builder's own state, its
        names for a later `add`, is left as it was)."""
        return self._standard[with_com_x, leg]

    def reset(self, snapshot: RobotSnapshot) -> OutputBuilder:
        """Starts a new stack of `snapshot` in the same arrays (the last stack's are reused)."""
        self._snap, self._names, self._rd1 = snapshot, [], []
        return self

    def _rows(self, names, relative_degree_one: bool = False) -> slice:
        """The rows of the next outputs `names`."""
        i = len(self._names)
        self._names.extend(names)
        if relative_degree_one:
            self._rd1.extend(range(i, i + len(names)))
        return slice(i, i + len(names))

    def add(self, name, y, J, Jdot_v, target) -> OutputBuilder:
        """A relative-degree-two output y(q) (y_dot = J v) with a target in time
        (y_d, y_d_dot, y_d_ddot)."""
        i = len(self._names)
        self._names.append(name)
        y_d, rate, accel = target
        self._y[i], self._y_d[i], self._eta[i] = y, y_d, y - y_d
        self._rate[i], self._bias[i] = rate, Jdot_v - accel
        self._J[i] = J
        return self

    def add_phase(self, name, y, J, Jdot_v, phase: Phase, target) -> OutputBuilder:
        """A relative-degree-two output y(q) with a target in the phase, y_d(tau(q)):
        target = (y_d, dy_d/dtau, d2y_d/dtau2) at phase.tau (phase_error)."""
        i = self._rows((name,)).start
        e, _, J_e, bias = phase_error(y, J, Jdot_v, self._snap.v, phase, target)
        self._y[i], self._y_d[i] = y, target[0]
        self._eta[i], self._rate[i] = e, 0.0
        self._J[i], self._bias[i] = J_e, bias
        return self

    def add_phases(self, names, y, J, Jdot_v, phase: Phase, targets) -> OutputBuilder:
        """`add_phase` for a block of n outputs at once: y (n,), J (n, nv), Jdot_v (n,) or a
        float, targets = (y_d, dy_d/dtau, d2y_d/dtau2), each (n,), at phase.tau (phase_error,
        row by row)."""
        rows = self._rows(names)
        y_d, dy, ddy = targets
        tau_dot = float(phase.J @ self._snap.v)
        self._y[rows], self._y_d[rows] = y, y_d
        np.subtract(y, y_d, out=self._eta[rows])
        self._rate[rows] = 0.0
        np.subtract(J, np.multiply.outer(dy, phase.J), out=self._J[rows])
        self._bias[rows] = Jdot_v - ddy * tau_dot**2 - dy * phase.Jdot_v
        return self

    def add_rate(self, name, y, J, Jdot_v, target) -> OutputBuilder:
        """A relative-degree-one output y = J v (e.g. the hip velocity of eq. 50), y_dot =
        J v_dot + Jdot_v, with target (y_d, y_d_dot)."""
        i = self._rows((name,), relative_degree_one=True).start
        self._y[i], self._y_d[i] = y, target[0]
        self._eta[i] = y - target[0]
        self._J[i] = J
        self._bias[i] = Jdot_v - target[1]
        return self

    def com_x(self, target) -> OutputBuilder:
        s = self._snap
        return self.add("com_x", s.com[0], s.J_com[0], s.com_Jdot_v[0], target)

    def com_z(self, target) -> OutputBuilder:
        s = self._snap
        return self.add("com_z", s.com[1], s.J_com[1], s.com_Jdot_v[1], target)

    def com(self, target_x, target_z) -> OutputBuilder:
        """com_x(target_x) then com_z(target_z), as one block (fewer numpy calls per tick)."""
        s = self._snap
        rows = self._rows(_COM_NAMES)
        (x_d, x_rate, x_accel), (z_d, z_rate, z_accel) = target_x, target_z
        self._y[rows] = s.com
        y_d = self._y_d[rows]
        y_d[:] = x_d, z_d
        np.subtract(s.com, y_d, out=self._eta[rows])
        self._rate[rows] = x_rate, z_rate
        self._J[rows] = s.J_com
        np.subtract(s.com_Jdot_v, (x_accel, z_accel), out=self._bias[rows])
        return self

    def torso_pitch(self, target) -> OutputBuilder:
        # The base's planar angle is a coordinate: its Jacobian is constant, Jdot_v = 0.
        return self.add("torso_pitch", self._snap.torso_pitch, self._torso_J, 0.0, target)

    def sole(self, leg: str, p, v, a) -> OutputBuilder:
        """The sole frame's x, z and pitch of `leg` with targets p, v, a (each [x, z, pitch]);
        the pitch turns about -y, so its rate is -wy. (The three `add`s of its outputs, as
        one block.)"""
        sole = self._snap.soles[leg]
        rows = self._rows(_SOLE_NAMES[leg])
        self._y[rows] = sole.pose
        self._y_d[rows] = p
        np.subtract(sole.pose, p, out=self._eta[rows])
        self._rate[rows] = v
        np.multiply(sole.J, _SOLE_SIGNS[:, None], out=self._J[rows])
        np.multiply(sole.Jdot_v, _SOLE_SIGNS, out=self._bias[rows])
        self._bias[rows] -= a
        return self

    def com_torso_sole(self, snapshot: RobotSnapshot, target_x, target_z, target_pitch,
                       leg: str | None = None, sole_target=None) -> OutputStack:  # fmt: skip
        """`reset(snapshot).com(target_x, target_z).torso_pitch(target_pitch)` (`.com_z(target_z)`
        for the COM's target_x None), then `.sole(leg, *sole_target)` unless leg is None, then
        `build()`: the same stack, bit for bit, in one compiled call
        (tick_kernels.com_torso_sole). Each target is (y_d, y_d_dot, y_d_ddot) (the sole's: p,
        v, a, each [x, z, pitch])."""
        self._snap, self._names, self._rd1 = snapshot, [], []  # as `reset`
        s = snapshot
        if leg is None:
            sole, (p, v, a) = s.soles[LEGS[0]], _NO_SOLE  # placeholders, not read
        else:
            sole, (p, v, a) = s.soles[leg], sole_target
        with_x = target_x is not None
        tick_kernels.com_torso_sole(
            s.com, s.J_com, s.com_Jdot_v, s.torso_pitch, s.v,
            with_x, *(target_x if with_x else _NO_TARGET), *target_z, *target_pitch,
            leg is not None, sole.pose, sole.J, sole.Jdot_v, p, v, a, self._work,
        )  # fmt: skip
        stack = self._standard[with_x, leg]
        self._names = list(stack.names)  # the builder's state as after `build` (a copy: the
        # stack's own names stay as they are whatever is added next)
        return stack

    def _view(self, names: list[str], k1: int) -> OutputStack:
        """The stack of the first len(names) rows, k1 of them of relative degree one."""
        k = len(names)
        return OutputStack(
            names=names,
            num_rd1=k1,
            y=self._y[:k],
            y_d=self._y_d[:k],
            eta=self._eta[: 2 * k - k1],
            J=self._J[:k],
            bias=self._bias[:k],
        )

    def _relative_degree_one_first(self) -> None:
        """Moves the relative-degree-one rows (added after others) to the front, in order."""
        k, rd1 = len(self._names), self._rd1
        order = rd1 + [i for i in range(k) if i not in set(rd1)]
        for values in (self._y, self._y_d, self._eta, self._rate, self._J, self._bias):
            values[:k] = values[order]
        self._names = [self._names[i] for i in order]
        self._rd1 = list(range(len(rd1)))

    def build(self) -> OutputStack:
        k, k1 = len(self._names), len(self._rd1)
        if self._rd1 != list(range(k1)):
            self._relative_degree_one_first()
        rd2, e2_dot = slice(k1, k), self._eta[k : 2 * k - k1]
        np.matmul(self._J[rd2], self._snap.v, out=e2_dot)  # one product for all
        e2_dot -= self._rate[rd2]
        return self._view(self._names, k1)
