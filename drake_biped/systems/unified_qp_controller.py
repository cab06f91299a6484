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
    on_ground,
    swing_target,
)
from drake_biped.controller_io import DIAG, DIAGNOSTICS, TRACKED, tracking_vector, write_diagnostics
from drake_biped.gait import GaitSchedule
from drake_biped.lipm_mpc_problem import MpcConfig
from drake_biped.model_params import LEGS
from drake_biped.outputs import OutputBuilder, OutputStack
from drake_biped.robot_model import RobotModel, RobotSnapshot
from drake_biped.unified_qp import UnifiedQp, UnifiedQpSolution

_COM_X = TRACKED.index("com_x")
# The `memory` state group: what one tick hands the next, besides torques and warm start.
MEMORY = (
    "com0_x",  # the initial COM x [m] (NaN until the first tick)
    "com0_z",  # the initial COM height [m], COM z's target (NaN until the first tick)
    # The LIPM's ZMP, the MPC's own state: x_z [m] at time lipm_time [s], moving at U_0 [m/s]
    # since (the last solution's), so x_z0 = lipm_zmp + (t - lipm_time) lipm_rate at any tick;
    # NaN until the first tick.
    "lipm_zmp",
    "lipm_rate",
    "lipm_time",
    "confirmed_step",  # contact_mode: the last single-support phase whose landing was seen
    "touchdown_time",  # contact_mode: when that landing was seen [s]
)
_MEM = {name: i for i, name in enumerate(MEMORY)}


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
    ZMP x_z0, which lives in the Context (time-stamped, moving at the last solution's U_0: h U_0
    per tick) (the chapter's third change: no ZMP feedback). Contact modes as ClfQpController
    (contact_mode.py).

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
    torques, references and warm start, lets the LIPM's ZMP move on at its last rate, and counts
    the failure; no output is ever NaN.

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
        self._memory = self.DeclareDiscreteState(
            np.array([np.nan, np.nan, np.nan, 0.0, np.nan, float(NO_CONFIRMED_STEP), 0.0])
        )
        self._tracking = self.DeclareDiscreteState(3 * len(TRACKED))
        self._zmp_ref = self.DeclareDiscreteState(3)
        self._com_ref = self.DeclareDiscreteState(3)
        self.DeclareStateOutputPort("actuation", self._u)
        self.DeclareStateOutputPort("diagnostics", self._diag)
        self.DeclareStateOutputPort("output_tracking", self._tracking)
        self.DeclareStateOutputPort("zmp_reference", self._zmp_ref)
        self.DeclareStateOutputPort("com_reference", self._com_ref)
        # A tick at initialization (no zero torques in the first step), then every period on
        # the plant's grid (offset 0, as the plant and ClfQpController: an offset of one period
        # lands a rounding error off it, and ticks then see the same plant state twice). The
        # time-stamped LIPM ZMP makes the repeated tick at t = 0 harmless.
        self.DeclareInitializationDiscreteUpdateEvent(self._tick)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._tick)

    def get_robot_state_input_port(self):
        return self._state_port

    def get_foot_wrench_input_port(self):
        return self._wrench_port

    # ---- one tick ---------------------------------------------------------------------------
    def _decision(self, context: Context, memory: np.ndarray) -> ContactDecision:
        wrench = self._wrench_port.Eval(context) if self._wrench_port.HasValue(context) else None
        return decide(
            self.schedule,
            context.get_time(),
            on_ground(wrench, self.switching),
            int(memory[_MEM["confirmed_step"]]),
            memory[_MEM["touchdown_time"]],
            self.switching,
            self._weight,
            self.config.min_normal_force,
        )

    def _outputs(self, context, snap, com0_z: float, decision: ContactDecision) -> OutputStack:
        builder = OutputBuilder(self.robot, snap).com_z((com0_z, 0.0, 0.0))
        builder.torso_pitch((0.0, 0.0, 0.0))
        if decision.swing is not None:
            p, v, a = swing_target(self.schedule, context.get_time(), decision, self.switching)
            builder.sole(decision.swing, p, v, a)
        return builder.build()

    def _problem(self, context: Context):
        """(snapshot, memory with the first tick's values filled in, decision, CLF outputs)."""
        snap: RobotSnapshot = self.robot.evaluate(self._state_port.Eval(context))
        memory = context.get_discrete_state(self._memory).value().copy()
        if np.isnan(memory[_MEM["com0_x"]]):
            memory[_MEM["com0_x"]], memory[_MEM["com0_z"]] = snap.com
        t = context.get_time()
        if np.isnan(memory[_MEM["lipm_zmp"]]):
            # The LIPM starts at rest under the COM.
            memory[_MEM["lipm_zmp"]], memory[_MEM["lipm_time"]] = snap.com[0], t
        decision = self._decision(context, memory)
        outputs = self._outputs(context, snap, memory[_MEM["com0_z"]], decision)
        return snap, memory, decision, outputs

    @staticmethod
    def _lipm_zmp_at(memory: np.ndarray, t: float) -> float:
        """x_z0 at time t [s]: the LIPM's ZMP moves at its last U_0 between solutions."""
        return float(
            memory[_MEM["lipm_zmp"]] + (t - memory[_MEM["lipm_time"]]) * memory[_MEM["lipm_rate"]]
        )

    def _solve(self, context: Context):
        """One tick's work: (snapshot, memory, decision, outputs, LIPM ZMP, solution)."""
        t = context.get_time()
        snap, memory, decision, outputs = self._problem(context)
        zmp_state = self._lipm_zmp_at(memory, t)
        warm = context.get_discrete_state(self._warm).value()
        sol = self.qp.solve(snap, decision.stance, outputs, t, zmp_state, warm, decision.fz_max)
        return snap, memory, decision, outputs, zmp_state, sol

    def solve_for(self, context: Context) -> UnifiedQpSolution:
        """The unified QP's solution for `context` (what the next tick computes)."""
        return self._solve(context)[-1]

    def _tick(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        start = time.perf_counter()
        t = context.get_time()
        diag = context.get_discrete_state(self._diag).value().copy()
        try:
            snap, memory, decision, outputs, zmp_state, sol = self._solve(context)
        except ValueError:
            # A non-finite state (the robot has blown up) makes no MPC problem: hold the
            # torques and count the failure rather than stop the simulation.
            diag[DIAG["num_failures"]] += 1
            diag[DIAG["qp_ok"]] = 0.0
            discrete_state.get_mutable_vector(self._diag).SetFromVector(diag)
            return EventStatus.Succeeded()
        com_ref = discrete_state.get_mutable_vector(self._com_ref)
        if sol.ok:
            discrete_state.get_mutable_vector(self._u).SetFromVector(sol.u)
            discrete_state.get_mutable_vector(self._warm).SetFromVector(sol.result.x)
            # x_z0 + h U_0 = sol.next_zmp_state at the next tick, the synthesis ZMP's time.
            memory[_MEM["lipm_zmp"]], memory[_MEM["lipm_time"]] = zmp_state, t
            memory[_MEM["lipm_rate"]] = sol.U[0]
            lo, hi = self.schedule.zmp_bounds(t)
            discrete_state.get_mutable_vector(self._zmp_ref).SetFromVector([sol.zmp, lo, hi])
            x0 = sol.mpc.x0
            com_ref.SetFromVector([x0[0], x0[1], sol.lipm_accel])
        # else: hold the last good torques and references (already in the state), the LIPM's
        # ZMP keeps its last rate; write_diagnostics counts the failure.
        memory[_MEM["confirmed_step"]] = decision.confirmed_step
        memory[_MEM["touchdown_time"]] = decision.touchdown_time
        discrete_state.get_mutable_vector(self._memory).SetFromVector(memory)
        tracking = tracking_vector(outputs)
        k = len(TRACKED)
        # COM x is planned, not tracked: report the full model's and the LIPM's, inactive.
        tracking[_COM_X], tracking[k + _COM_X] = snap.com[0], com_ref.GetAtIndex(0)
        discrete_state.get_mutable_vector(self._tracking).SetFromVector(tracking)
        write_diagnostics(
            diag, sol.ok, sol.result, sol.clf.V, sol.delta, decision, time.perf_counter() - start
        )
        discrete_state.get_mutable_vector(self._diag).SetFromVector(diag)
        return EventStatus.Succeeded()
