"""The RES-CLF-QP controller as a sample-and-hold LeafSystem."""

import time

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_biped.clf_qp import ClfQp, ClfQpConfig, ClfQpSolution
from drake_biped.outputs import OutputBuilder
from drake_biped.robot_model import RobotModel, RobotSnapshot

DOUBLE_SUPPORT = ("left", "right")
MODES = {DOUBLE_SUPPORT: 0, ("left",): 1, ("right",): 2}
# The `diagnostics` output, one entry per name.
DIAGNOSTICS = (
    "qp_ok",  # 1 if this tick's QP solved, else 0 (the last good torques were held)
    "qp_solve_time",  # the solver's own time [s]
    "tick_time",  # wall time of the whole controller tick [s]
    "clf_value",  # V of eq. (29)
    "clf_relaxation",  # delta of eq. (33)
    "num_failures",  # QP failures so far
    "mode",  # 0 double support, 1 left stance, 2 right stance
    "qp_iterations",
)
_DIAG = {name: i for i, name in enumerate(DIAGNOSTICS)}


class ClfQpController(LeafSystem):
    """Double-support RES-CLF-QP that holds the COM and the torso (standing).

    Every `period` it reads the robot's state, solves the QP of clf_qp.py and holds the torques
    in its state until the next tick (sample and hold: no algebraic loop, one tick of delay as on
    hardware). Outputs: COM x, COM z (held at their initial values unless `com_reference` is
    connected) and the torso's pitch (0, upright).

    .. pydrake_system::

        name: ClfQpController
        input_ports:
        - robot_state
        - com_reference (optional)
        output_ports:
        - actuation
        - diagnostics

    - robot_state: the plant's state (q, v).
    - com_reference: desired COM [x, z, xdot, zdot, xddot, zddot] in world [m, m/s, m/s^2].
    - actuation: joint torques [N m] in the model's actuator order.
    - diagnostics: the entries of DIAGNOSTICS.

    Args:
        model: the model file, parsed into the controller's own plant.
        config: the QP's gains and limits.
        period: the control tick [s].
    """

    def __init__(self, model: str, config: ClfQpConfig, period: float = 0.001):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self.robot = RobotModel(model)
        self.config = config
        self.period = period
        self.qp = ClfQp(config, self.robot.B, {DOUBLE_SUPPORT: 3})
        nx = self.robot.indices.nq + self.robot.indices.nv
        nu = self.robot.indices.nu
        self._nu = nu
        self._state_port = self.DeclareVectorInputPort("robot_state", nx)
        self._com_port = self.DeclareVectorInputPort("com_reference", 6)
        self._u = self.DeclareDiscreteState(nu)
        self._diag = self.DeclareDiscreteState(len(DIAGNOSTICS))
        # Warm start: the last solution [u, delta].
        self._warm = self.DeclareDiscreteState(nu + 1)
        # The initial COM (x, z), captured at the first tick (NaN until then): the standing
        # target when `com_reference` is not connected.
        self._com0 = self.DeclareDiscreteState(np.full(2, np.nan))
        self.DeclareStateOutputPort("actuation", self._u)
        self.DeclareStateOutputPort("diagnostics", self._diag)
        self.DeclareInitializationDiscreteUpdateEvent(self._tick)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._tick)

    def get_robot_state_input_port(self):
        return self._state_port

    def get_com_reference_input_port(self):
        return self._com_port

    def _com_target(self, context, com0: np.ndarray) -> np.ndarray:
        if self._com_port.HasValue(context):
            return self._com_port.Eval(context)
        return np.array([com0[0], com0[1], 0.0, 0.0, 0.0, 0.0])

    def solve_for(self, context) -> ClfQpSolution:
        """The QP solution for `context`'s inputs and state (what the next tick computes)."""
        snap = self.robot.evaluate(self._state_port.Eval(context))
        com0 = self._captured_com(context, snap)
        return self._solve(context, snap, com0, context.get_discrete_state(self._warm).value())

    def _captured_com(self, context, snap: RobotSnapshot) -> np.ndarray:
        com0 = context.get_discrete_state(self._com0).value()
        return snap.com if np.isnan(com0[0]) else com0

    def _solve(self, context, snap: RobotSnapshot, com0, warm) -> ClfQpSolution:
        com = self._com_target(context, com0)
        outputs = (
            OutputBuilder(self.robot, snap)
            .com_x((com[0], com[2], com[4]))
            .com_z((com[1], com[3], com[5]))
            .torso_pitch((0.0, 0.0, 0.0))
            .build()
        )
        return self.qp.solve(snap, DOUBLE_SUPPORT, outputs, initial_guess=warm)

    def _tick(self, context, discrete_state) -> EventStatus:
        start = time.perf_counter()
        warm = context.get_discrete_state(self._warm).value()
        diag = context.get_discrete_state(self._diag).value().copy()
        snap = self.robot.evaluate(self._state_port.Eval(context))
        com0 = self._captured_com(context, snap)
        discrete_state.get_mutable_vector(self._com0).SetFromVector(com0)
        sol = self._solve(context, snap, com0, warm)
        ok = sol.result.ok and bool(np.all(np.isfinite(sol.u)))
        if ok:
            discrete_state.get_mutable_vector(self._u).SetFromVector(sol.u)
            discrete_state.get_mutable_vector(self._warm).SetFromVector(sol.result.x)
        else:
            # Hold the last good torques (already in the state) and count the failure.
            diag[_DIAG["num_failures"]] += 1
        diag[_DIAG["qp_ok"]] = float(ok)
        diag[_DIAG["qp_solve_time"]] = sol.result.solve_time
        diag[_DIAG["clf_value"]] = sol.V
        diag[_DIAG["clf_relaxation"]] = sol.delta if ok else np.nan
        diag[_DIAG["mode"]] = MODES[DOUBLE_SUPPORT]
        diag[_DIAG["qp_iterations"]] = sol.result.iterations
        diag[_DIAG["tick_time"]] = time.perf_counter() - start
        discrete_state.get_mutable_vector(self._diag).SetFromVector(diag)
        return EventStatus.Succeeded()


__all__ = ["ClfQpController", "DIAGNOSTICS", "BasicVector"]
