"""The unified QP (eq. 37) as a sample-and-hold LeafSystem: planning and control at once."""

import time

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from drake_biped.clf_qp import ClfQpConfig
from drake_biped.contact_mode import (
    NO_CONFIRMED_STEP,
    ContactDecision,
    ContactSwitchConfig,
    decide,
    swing_target,
)
from drake_biped.gait import GaitSchedule
from drake_biped.lipm_mpc_problem import MpcConfig
from drake_biped.model_params import LEGS
from drake_biped.outputs import OutputBuilder, OutputStack
from drake_biped.robot_model import RobotModel, RobotSnapshot
from drake_biped.systems.clf_qp_controller import DIAGNOSTICS, MODES, TRACKED, _tracking_vector
from drake_biped.unified_qp import UnifiedQp, UnifiedQpSolution

_DIAG = {name: i for i, name in enumerate(DIAGNOSTICS)}
_COM_X = TRACKED.index("com_x")


class UnifiedQpController(LeafSystem):
    """
    .. pydrake_system::

        name: UnifiedQpController
        input_ports:
        - robot_state
        - foot_wrench (optional)
        output_ports:
        - actuation
        - diagnostics
        - output_tracking
        - zmp_reference
        - com_reference

    The unified QP of eq. 37 (unified_qp.py): every `period` it plans the COM with the LIPM-MPC
    and computes the torques of the RES-CLF-QP in one QP over [u; U; delta], tied by the
    synthesis equality (the full model's COM x acceleration equals the LIPM's), and holds the
    torques in its state until the next tick (sample and hold, one tick of delay).

    CLF outputs: COM z (held at its initial height), torso pitch (0) and, in single support,
    the swing sole's x, z and pitch; COM x is not tracked (the chapter's first change), the MPC
    plans it. The MPC starts from the full model's COM position and velocity and the LIPM's own
    ZMP x_z0, which lives in the Context and advances by h U_0 each tick (the chapter's third
    change: no ZMP feedback). Contact modes as ClfQpController (contact_mode.py).

    - robot_state: the plant's state (q, v).
    - foot_wrench: measured [Fx, Fz, My] of the left and right soles (FootWrenchSensor), which
      confirms touchdowns; without it the schedule alone decides.
    - actuation: joint torques [N m] in the model's actuator order.
    - diagnostics: the entries of DIAGNOSTICS (clf_qp_controller.py).
    - output_tracking: TRACKED's actual, desired and active values; com_x is reported (actual:
      the full model's, desired: the LIPM's) but inactive.
    - zmp_reference: [x_z, lo, hi] [m]: the synthesis ZMP the full model is asked to realize
      and the schedule's support interval now.
    - com_reference: the LIPM now, [x_c [m], xdot_c [m/s], xddot_c [m/s^2]]; x_c and xdot_c are
      the full model's (the MPC's initial state), xddot_c = omega^2 (x_c - x_z).

    On a failed solve (solver status, NaN, or the MPC's ZMP outside its bounds) it holds the last
    torques, the LIPM's ZMP and the warm start, and counts the failure; no output is ever NaN.

    Args:
        model: the model file, parsed into the controller's own plant.
        config: the CLF-QP's gains and limits; its solver solves the unified QP.
        mpc_config: the LIPM-MPC's parameters (its own `solver` is not used).
        schedule: the walk.
        period: the control tick h [s].
        switching: the contact-switching thresholds.
        synthesis_zmp: which x_z enters the synthesis equality (unified_qp.SYNTHESIS_ZMP).
    """

    def __init__(
        self,
        model: str,
        config: ClfQpConfig,
        mpc_config: MpcConfig,
        schedule: GaitSchedule,
        period: float = 0.001,
        switching: ContactSwitchConfig | None = None,
        synthesis_zmp: str = "next_tick",
    ):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self.robot = RobotModel(model)
        self.config, self.mpc_config = config, mpc_config
        self.schedule = schedule
        self.period = period
        self.switching = switching or ContactSwitchConfig()
        self.qp = UnifiedQp(config, self.robot.B, mpc_config, schedule, period, synthesis_zmp)
        self._weight = self.robot.plant.CalcTotalMass(self.robot.context) * 9.81
        nx = self.robot.indices.nq + self.robot.indices.nv
        nu = self.robot.indices.nu
        self._state_port = self.DeclareVectorInputPort("robot_state", nx)
        self._wrench_port = self.DeclareVectorInputPort("foot_wrench", 3 * len(LEGS))
        self._u = self.DeclareDiscreteState(nu)
        self._diag = self.DeclareDiscreteState(len(DIAGNOSTICS))
        self._warm = self.DeclareDiscreteState(self.qp.num_vars)  # last solution, solver coords
        # The initial COM (x, z) and the LIPM's ZMP x_z0 [m]: NaN until the first tick.
        self._com0 = self.DeclareDiscreteState(np.full(2, np.nan))
        self._zmp_state = self.DeclareDiscreteState(np.full(1, np.nan))
        self._tracking = self.DeclareDiscreteState(3 * len(TRACKED))
        self._confirmed = self.DeclareDiscreteState(np.array([float(NO_CONFIRMED_STEP)]))
        self._zmp_ref = self.DeclareDiscreteState(3)
        self._com_ref = self.DeclareDiscreteState(3)
        self.DeclareStateOutputPort("actuation", self._u)
        self.DeclareStateOutputPort("diagnostics", self._diag)
        self.DeclareStateOutputPort("output_tracking", self._tracking)
        self.DeclareStateOutputPort("zmp_reference", self._zmp_ref)
        self.DeclareStateOutputPort("com_reference", self._com_ref)
        # One tick at initialization, then every period from t = period: the LIPM's ZMP
        # advances by h U_0 once per tick.
        self.DeclareInitializationDiscreteUpdateEvent(self._tick)
        self.DeclarePeriodicDiscreteUpdateEvent(period, period, self._tick)

    def get_robot_state_input_port(self):
        return self._state_port

    def get_foot_wrench_input_port(self):
        return self._wrench_port

    # ---- one tick ---------------------------------------------------------------------------
    def _decision(self, context: Context) -> ContactDecision:
        on_ground = None
        if self._wrench_port.HasValue(context):
            fz = self._wrench_port.Eval(context)[1::3]
            on_ground = {leg: fz[k] > self.switching.contact_force for k, leg in enumerate(LEGS)}
        confirmed = int(context.get_discrete_state(self._confirmed).value()[0])
        return decide(
            self.schedule,
            context.get_time(),
            on_ground,
            confirmed,
            self.switching,
            self._weight,
            self.config.min_normal_force,
        )

    def _outputs(self, context, snap, com0, decision: ContactDecision) -> OutputStack:
        builder = OutputBuilder(self.robot, snap).com_z((com0[1], 0.0, 0.0))
        builder.torso_pitch((0.0, 0.0, 0.0))
        if decision.swing is not None:
            p, v, a = swing_target(self.schedule, context.get_time(), decision, self.switching)
            builder.sole(decision.swing, p, v, a)
        return builder.build()

    def _problem(self, context: Context):
        snap: RobotSnapshot = self.robot.evaluate(self._state_port.Eval(context))
        com0 = context.get_discrete_state(self._com0).value()
        if np.isnan(com0[0]):
            com0 = snap.com.copy()
        zmp_state = context.get_discrete_state(self._zmp_state).value()[0]
        if np.isnan(zmp_state):
            zmp_state = float(snap.com[0])  # the LIPM starts at rest under the COM
        decision = self._decision(context)
        outputs = self._outputs(context, snap, com0, decision)
        return snap, com0, zmp_state, decision, outputs

    def solve_for(self, context: Context) -> UnifiedQpSolution:
        """The unified QP's solution for `context` (what the next tick computes)."""
        snap, _, zmp_state, decision, outputs = self._problem(context)
        warm = context.get_discrete_state(self._warm).value()
        return self.qp.solve(
            snap, decision.stance, outputs, context.get_time(), zmp_state, warm, decision.fz_max
        )

    def _tick(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        start = time.perf_counter()
        t = context.get_time()
        diag = context.get_discrete_state(self._diag).value().copy()
        snap, com0, zmp_state, decision, outputs = self._problem(context)
        warm = context.get_discrete_state(self._warm).value()
        sol = self.qp.solve(snap, decision.stance, outputs, t, zmp_state, warm, decision.fz_max)
        if sol.ok:
            discrete_state.get_mutable_vector(self._u).SetFromVector(sol.u)
            discrete_state.get_mutable_vector(self._warm).SetFromVector(sol.result.x)
            discrete_state.get_mutable_vector(self._zmp_state).SetAtIndex(0, sol.next_zmp_state)
            lo, hi = self.schedule.zmp_bounds(t)
            discrete_state.get_mutable_vector(self._zmp_ref).SetFromVector([sol.zmp, lo, hi])
            x0 = sol.mpc.x0
            discrete_state.get_mutable_vector(self._com_ref).SetFromVector(
                [x0[0], x0[1], sol.lipm_accel]
            )
        else:
            # Hold the last good torques, LIPM ZMP and references (already in the state).
            diag[_DIAG["num_failures"]] += 1
            if np.isnan(context.get_discrete_state(self._zmp_state).value()[0]):
                discrete_state.get_mutable_vector(self._zmp_state).SetAtIndex(0, zmp_state)
        discrete_state.get_mutable_vector(self._com0).SetFromVector(com0)
        discrete_state.get_mutable_vector(self._confirmed).SetFromVector(
            [float(decision.confirmed_step)]
        )
        tracking = _tracking_vector(outputs, snap.v)
        k = len(TRACKED)
        com_ref = discrete_state.get_vector(self._com_ref).value()
        tracking[_COM_X], tracking[k + _COM_X] = snap.com[0], com_ref[0]  # inactive: planned
        discrete_state.get_mutable_vector(self._tracking).SetFromVector(tracking)
        diag[_DIAG["qp_ok"]] = float(sol.ok)
        diag[_DIAG["qp_solve_time"]] = sol.result.solve_time
        diag[_DIAG["clf_value"]] = sol.clf.V
        diag[_DIAG["clf_relaxation"]] = sol.delta if sol.ok else 0.0
        diag[_DIAG["mode"]] = MODES[decision.stance]
        diag[_DIAG["qp_iterations"]] = sol.result.iterations
        diag[_DIAG["late_touchdown"]] = float(decision.late)
        diag[_DIAG["tick_time"]] = time.perf_counter() - start
        discrete_state.get_mutable_vector(self._diag).SetFromVector(diag)
        return EventStatus.Succeeded()
