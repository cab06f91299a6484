"""The RES-CLF-QP controller as a sample-and-hold LeafSystem: standing and ZMP walking."""

import time

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_biped.clf_qp import ClfQp, ClfQpConfig, ClfQpSolution
from drake_biped.contact_mode import (
    BOTH,
    NO_CONFIRMED_STEP,
    ContactDecision,
    ContactSwitchConfig,
    decide,
    on_ground,
    swing_target,
)
from drake_biped.controller_io import DIAGNOSTICS, TRACKED, tracking_vector, write_diagnostics
from drake_biped.gait import GaitSchedule
from drake_biped.model_params import LEGS
from drake_biped.outputs import OutputBuilder, OutputStack
from drake_biped.robot_model import RobotModel, RobotSnapshot


class ClfQpController(LeafSystem):
    """RES-CLF-QP over the torques with ZMP, torque, friction and normal-force rows (clf_qp.py).

    Every `period` it reads the robot's state, decides which soles support it, solves the QP and
    holds the torques in its state until the next tick (sample and hold: no algebraic loop, one
    tick of delay as on hardware).

    Outputs tracked (chapter, "Setup for Nonlinear CLF-QP"): COM x (from `com_reference`, else
    held where it started), COM z (held at its initial height), the torso's pitch (0, upright)
    and, in single support, the swing sole's x, z and pitch (the gait schedule's polynomials).
    Without a schedule the robot stands in double support.

    .. pydrake_system::

        name: ClfQpController
        input_ports:
        - robot_state
        - com_reference (optional)
        - foot_wrench (optional)
        output_ports:
        - actuation
        - diagnostics
        - output_tracking

    - robot_state: the plant's state (q, v).
    - com_reference: the planned COM x [x [m], xdot [m/s], xddot [m/s^2]] (the LIPM-MPC's).
    - foot_wrench: measured [Fx, Fz, My] of the left and right soles (FootWrenchSensor), which
      confirms touchdowns (contact_mode.py); without it the schedule alone decides.
    - actuation: joint torques [N m] in the model's actuator order.
    - diagnostics: the entries of DIAGNOSTICS.
    - output_tracking: for the outputs TRACKED, their actual values, then desired values, then
      1/0 whether each is tracked now.

    Args:
        model: the model file, parsed into the controller's own plant.
        config: the QP's gains and limits.
        period: the control tick [s].
        schedule: the walk (footsteps, phases, swing references); None to stand.
        switching: the contact-switching thresholds (with a schedule).
    """

    def __init__(
        self,
        model: str,
        config: ClfQpConfig,
        period: float = 0.001,
        schedule: GaitSchedule | None = None,
        switching: ContactSwitchConfig | None = None,
    ):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self.robot = RobotModel(model)
        self.config = config
        self.period = period
        self.schedule = schedule
        self.switching = switching or ContactSwitchConfig()
        modes = {BOTH: 3}
        if schedule is not None:
            modes.update({(leg,): 6 for leg in LEGS})
        self.qp = ClfQp(config, self.robot.B, modes)
        plant = self.robot.plant
        self._weight = plant.CalcTotalMass(self.robot.context) * 9.81
        nx = self.robot.indices.nq + self.robot.indices.nv
        nu = self.robot.indices.nu
        self._state_port = self.DeclareVectorInputPort("robot_state", nx)
        self._com_port = self.DeclareVectorInputPort("com_reference", 3)
        self._wrench_port = self.DeclareVectorInputPort("foot_wrench", 3 * len(LEGS))
        self._u = self.DeclareDiscreteState(nu)
        self._diag = self.DeclareDiscreteState(len(DIAGNOSTICS))
        self._warm = self.DeclareDiscreteState(nu + 1)  # the last solution [u, delta]
        # The initial COM (x, z), captured at the first tick (NaN until then).
        self._com0 = self.DeclareDiscreteState(np.full(2, np.nan))
        self._tracking = self.DeclareDiscreteState(3 * len(TRACKED))
        # contact_mode's memory: [confirmed step, its touchdown time [s]].
        self._confirmed = self.DeclareDiscreteState(np.array([float(NO_CONFIRMED_STEP), 0.0]))
        self.DeclareStateOutputPort("actuation", self._u)
        self.DeclareStateOutputPort("diagnostics", self._diag)
        self.DeclareStateOutputPort("output_tracking", self._tracking)
        self.DeclareInitializationDiscreteUpdateEvent(self._tick)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._tick)

    def get_robot_state_input_port(self):
        return self._state_port

    def get_com_reference_input_port(self):
        return self._com_port

    def get_foot_wrench_input_port(self):
        return self._wrench_port

    # ---- one tick ---------------------------------------------------------------------------
    def _captured_com(self, context, snap: RobotSnapshot) -> np.ndarray:
        com0 = context.get_discrete_state(self._com0).value()
        return snap.com.copy() if np.isnan(com0[0]) else com0

    def _decision(self, context) -> ContactDecision:
        if self.schedule is None:
            return ContactDecision(BOTH, None, False, NO_CONFIRMED_STEP, 0.0, {})
        wrench = self._wrench_port.Eval(context) if self._wrench_port.HasValue(context) else None
        confirmed, touchdown_time = context.get_discrete_state(self._confirmed).value()
        return decide(
            self.schedule,
            context.get_time(),
            on_ground(wrench, self.switching),
            int(confirmed),
            touchdown_time,
            self.switching,
            self._weight,
            self.config.min_normal_force,
        )

    def _outputs(self, context, snap, com0, decision: ContactDecision) -> OutputStack:
        if self._com_port.HasValue(context):
            com_x = self._com_port.Eval(context)
        else:
            com_x = (com0[0], 0.0, 0.0)
        builder = (
            OutputBuilder(self.robot, snap)
            .com_x(com_x)
            .com_z((com0[1], 0.0, 0.0))
            .torso_pitch((0.0, 0.0, 0.0))
        )
        if decision.swing is not None:
            p, v, a = swing_target(self.schedule, context.get_time(), decision, self.switching)
            builder.sole(decision.swing, p, v, a)
        return builder.build()

    def _solve(self, context):
        """One tick's work: (snapshot, captured COM, contact decision, outputs, QP solution)."""
        snap = self.robot.evaluate(self._state_port.Eval(context))
        com0 = self._captured_com(context, snap)
        decision = self._decision(context)
        outputs = self._outputs(context, snap, com0, decision)
        warm = context.get_discrete_state(self._warm).value()
        sol = self.qp.solve(snap, decision.stance, outputs, warm, decision.fz_max)
        return snap, com0, decision, outputs, sol

    def solve_for(self, context) -> ClfQpSolution:
        """The QP solution for `context`'s inputs and state (what the next tick computes)."""
        return self._solve(context)[-1]

    def _tick(self, context, discrete_state) -> EventStatus:
        start = time.perf_counter()
        diag = context.get_discrete_state(self._diag).value().copy()
        snap, com0, decision, outputs, sol = self._solve(context)
        ok = sol.result.ok  # ParametricQp: solved, and every entry finite
        if ok:
            discrete_state.get_mutable_vector(self._u).SetFromVector(sol.u)
            discrete_state.get_mutable_vector(self._warm).SetFromVector(sol.result.x)
        # else: hold the last good torques (already in the state); the failure is counted.
        discrete_state.get_mutable_vector(self._com0).SetFromVector(com0)
        discrete_state.get_mutable_vector(self._confirmed).SetFromVector(
            [float(decision.confirmed_step), decision.touchdown_time]
        )
        discrete_state.get_mutable_vector(self._tracking).SetFromVector(tracking_vector(outputs))
        write_diagnostics(
            diag, ok, sol.result, sol.V, sol.delta, decision, time.perf_counter() - start
        )
        discrete_state.get_mutable_vector(self._diag).SetFromVector(diag)
        return EventStatus.Succeeded()
