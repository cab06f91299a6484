"""ZMP walking with the separate LIPM-MPC: the CLF-QP tracks the planned COM (eqs. 21-36).

Also the pieces every task on the gait schedule shares: the contact decision kept in memory
(`ScheduledContact`, contact_mode.py) and the swing sole's outputs.
"""

import dataclasses
from math import inf

import numpy as np

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import (
    BOTH,
    NO_CONFIRMED_STEP,
    OUT_CAPS,
    OUT_SIZE,
    OUT_TARGET,
    STANCES,
    ContactDecision,
    ContactSwitchConfig,
    phase_table,
    swing_target,
    walk_contact,
    walk_parameters,
)
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.tick_kernels import walk_plan
from drake_biped.model_params import LEGS
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc_problem import MpcConfig
from drake_biped.systems.lipm_mpc_planner import plan_com_reference, plan_size
from drake_biped.tasks.base import Plan, Task, Tick
from drake_biped.tasks.stand import COM_MEMORY, check_memory_slots

ZMP_TRACKED = ("com_x", "com_z", "torso_pitch", "swing_x", "swing_z", "swing_pitch")
CONTACT_MEMORY = (
    ("confirmed_step", float(NO_CONFIRMED_STEP)),  # the last single-support phase seen landing
    ("touchdown_time", 0.0),  # when that landing was seen [s]
)
LEFT, RIGHT = LEGS  # the order of walk_contact's caps
WRENCH_INPUT = ("foot_wrench", 3 * len(LEGS))  # FootWrenchSensor's [Fx, Fz, My] per leg


@dataclasses.dataclass
class LipmConfig:
    """The LIPM-MPC's problem (MpcConfig less the COM height, which comes from the robot, and
    less the solver, which is the planner's or the unified QP's)."""

    dt: float = 0.1  # MPC sampling time [s] (Table 1)
    horizon_steps: int = 30  # N: a 3 s horizon (Table 1)
    w1: float = 1.0  # weight on the ZMP rate (COM_replan.m's w1)
    cost: str = "eq36"  # "eq36" (ZMP tracking) or "source" (COM_replan.m's COM terms)
    w2: float = 0.1  # eq36: on ZMP tracking; source: on the COM position (COM_replan.m's w2)
    w3: float = 0.1  # source only: on the COM velocity (COM_replan.m's w3)
    w_goal: float = 10.0  # weight on the soft COM goal
    terminal_constraints: bool = False  # COM position and velocity equalities at the horizon end
    discretization: str = "exact"  # "exact" or "euler" (eq. 26)

    def mpc_config(self, com_height: float, solver: str | None = None) -> MpcConfig:
        """The MpcConfig of these settings for a LIPM of COM height z0 = com_height [m]
        (`solver`: the MPC's own, when it solves alone; MpcConfig's default otherwise)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(LipmConfig)}
        if solver is not None:
            fields["solver"] = solver
        return MpcConfig(com_height=com_height, **fields)


@dataclasses.dataclass
class PlannerConfig(LipmConfig):
    """The separate LIPM-MPC planner (LipmMpcPlanner): the problem, its solver and period."""

    solver: str = "clarabel"  # "clarabel" or "osqp"
    replan_period: float = 0.1  # [s]
    # Opt-in: re-plan from the COM velocity filtered at every control tick, the time constant
    # [s] of the planner's observer (systems/lipm_mpc_planner.ComVelocityFilter); None: from
    # the velocity read at the re-plan. predict: the observer predicts with the LIPM.
    com_velocity_time_constant: float | None = None
    com_velocity_predict: bool = True
    com_velocity_period: float | None = None  # [s] the filter's update period; None: the tick

    def mpc_config(self, com_height: float, solver: str | None = None) -> MpcConfig:
        return super().mpc_config(com_height, solver or self.solver)


@dataclasses.dataclass
class ZmpWalking:
    """Walk with the separate LIPM-MPC planner and the CLF-QP (tasks/zmp_tracking.py)."""

    gait: GaitConfig = dataclasses.field(default_factory=GaitConfig)
    planner: PlannerConfig = dataclasses.field(default_factory=PlannerConfig)
    switching: ContactSwitchConfig = dataclasses.field(default_factory=ContactSwitchConfig)


def swing_tracked_name(output_name: str) -> str:
    """A sole output "<leg>_sole_<axis>" is reported as the swing sole's, "swing_<axis>"."""
    for axis in ("x", "z", "pitch"):
        if output_name.endswith(f"_sole_{axis}"):
            return f"swing_{axis}"
    return output_name


class ScheduledContact:
    """The gait schedule's contact decision, confirmed by the measured foot wrench, with its
    memory in a task's (CONTACT_MEMORY): contact_mode's `decide` and `swing_target` in one
    compiled call (`walk_contact`, the same numbers).

    Two paths over the one walk_contact: ZmpTrackingTask calls `walk_plan` (the decision, its
    memory and the outputs in one compiled call) and `supported_caps`; UnifiedZmpTask calls
    `decide`, `swing_target` and, in its update, `remember`."""

    def __init__(
        self, schedule: GaitSchedule, switching: ContactSwitchConfig, robot: RobotModel, config
    ):
        self.schedule, self.switching = schedule, switching
        self.weight = robot.plant.CalcTotalMass(robot.context) * 9.81
        self.min_normal_force = config.min_normal_force
        self._phases = phase_table(schedule)
        self._parameters = walk_parameters(
            switching, self.weight, self.min_normal_force, schedule.config.stride_height
        )
        self._out, self._no_wrench = np.zeros(OUT_SIZE), np.zeros(3 * len(LEGS))
        self._caps = self._out[OUT_CAPS : OUT_CAPS + 2]  # [left, right]
        p, v, a = (self._out[OUT_TARGET + 3 * i : OUT_TARGET + 3 * i + 3] for i in range(3))
        self._target = (p, v, a)
        self._decided = (None, None)  # (t, decision) of the last `decide` (its target: _out's)

    def walk_plan(self, tick: Tick, wrench, com_ref: np.ndarray, with_ref: bool, work) -> int:
        """tick_kernels.walk_plan on this schedule's tables: capture_com, the decision and
        swing target (`decide`'s, into its buffer) with the confirmed step and touchdown time
        kept in tick.memory (`remember`'s), and the outputs into `work` (COM x at com_ref if
        with_ref; `wrench`: the foot_wrench input, None if not connected). Returns its key."""
        s = tick.snap
        return walk_plan(
            tick.t, self._no_wrench if wrench is None else wrench, wrench is not None,
            tick.memory, com_ref, with_ref, self._phases, self._parameters, self._out, s.com,
            s.J_com, s.com_Jdot_v, s.torso_pitch, s.v, s.J_soles, s.Jdot_v_soles,
            s.soles[LEFT].pose, s.soles[RIGHT].pose, work,
        )  # fmt: skip

    def supported_caps(self) -> list[float]:
        """The last decision's caps of the left and right soles' normal force [N] (inf: none)."""
        return self._caps.tolist()

    def decide(self, task: Task, tick: Tick) -> ContactDecision:
        wrench = tick.input("foot_wrench")
        out = self._out
        walk_contact(
            tick.t,
            self._no_wrench if wrench is None else wrench,
            wrench is not None,
            int(task.mem(tick, "confirmed_step")),
            task.mem(tick, "touchdown_time"),
            self._phases,
            self._parameters,
            out,
        )
        stance, swing, late, confirmed, touchdown, capped, cap_left, cap_right = out[
            :OUT_TARGET
        ].tolist()  # Python floats: cheaper
        decision = ContactDecision(
            STANCES[int(stance)],
            None if swing < 0 else LEGS[int(swing)],
            late > 0.0,
            int(confirmed),
            touchdown,
            {LEFT: cap_left, RIGHT: cap_right} if capped else {},
        )
        self._decided = (tick.t, decision)
        return decision

    def remember(self, task: Task, tick: Tick, decision: ContactDecision) -> None:
        task.set_mem(tick, "confirmed_step", decision.confirmed_step)
        task.set_mem(tick, "touchdown_time", decision.touchdown_time)

    def swing_target(self, t: float, decision: ContactDecision):
        """(p, v, a) of the swing sole [x, z, pitch] (contact_mode.swing_target), or None
        without a swing foot."""
        if decision.swing is None:
            return None
        if self._decided[1] is decision and self._decided[0] == t:
            return self._target  # `decide`'s (views, overwritten by the next decide)
        return swing_target(self.schedule, t, decision, self.switching)


class ZmpTrackingTask(Task):
    """Tracks COM x (the LIPM-MPC's plan at `com_reference`, else held where it started),
    COM z (held at its initial height), the torso's pitch (0) and, in single support, the
    swing sole's x, z and pitch (the gait schedule's polynomials), on the schedule's contacts.

    - plan: the LIPM-MPC's plan (LipmMpcPlanner's plan_output, with `plan` given): the tick
      computes the planned COM x at its time from it (plan_com_reference, the planner's
      com_reference to the bit), with no Python call of the planner's per step.
    - com_reference: the planned COM x [x [m], xdot [m/s], xddot [m/s^2]] (LipmMpcPlanner),
      read when `plan` is not connected.
    - foot_wrench: measured [Fx, Fz, My] of the left and right soles (FootWrenchSensor), which
      confirms touchdowns (contact_mode.py); without it the schedule alone decides.

    Args:
        schedule: the walk.
        switching: the contact-switching thresholds.
        plan: the planner's MPC parameters (horizon, dT, omega): the task then has the `plan`
            input; None: com_reference alone.
    """

    tracked = ZMP_TRACKED
    inputs = (("com_reference", 3), WRENCH_INPUT)
    memory = COM_MEMORY + CONTACT_MEMORY

    def __init__(
        self,
        schedule: GaitSchedule,
        switching: ContactSwitchConfig | None = None,
        plan: MpcConfig | None = None,
    ):
        self.schedule = schedule
        self.switching = switching or ContactSwitchConfig()
        self.plan_config = plan
        if plan is not None:
            self._plan_args = (plan.horizon_steps, plan.dt, plan.omega)
            self.inputs = (*self.inputs, ("plan", plan_size(plan.horizon_steps)))

    def build(self, robot: RobotModel, config: ClfQpConfig, period: float) -> int:
        self.robot = robot
        self.builder = OutputBuilder(robot)  # reset every tick
        self.contact = ScheduledContact(self.schedule, self.switching, robot, config)
        modes = {BOTH: 3, **{(leg,): 6 for leg in LEGS}}
        limits = robot.torque_limits(config.torque_limit)
        walk_zmp = (self.schedule.config.zmp_back, self.schedule.config.zmp_front)
        self.qp = ClfQp(config, robot.B, modes, torque_limits=limits, zmp_bounds=walk_zmp)
        check_memory_slots(self, 4)
        # The tick's plans, one per walk_plan key (supported; each stance, on time or late),
        # made once: the tick refills the supported one's caps and the workspace the stacks
        # view (a plan is valid until the next tick, as the builder's stacks).
        stack = self.builder.standard_stack
        self._plans = [Plan(ClfProblem(BOTH, stack(True, None), {LEFT: inf, RIGHT: inf}))]
        for late in (False, True):
            for stance in STANCES[1:]:
                swing = RIGHT if stance == (LEFT,) else LEFT
                self._plans.append(Plan(ClfProblem(stance, stack(True, swing), {}), late=late))
        self._supported_caps = self._plans[0].problem.fz_max
        self._com_ref = np.zeros(3)  # the plan port's COM x target
        return self.qp.layout.size

    def plan(self, tick: Tick) -> Plan:
        """capture_com, ScheduledContact's decide, swing_target and remember, and the outputs
        (OutputBuilder.com_torso_sole) in one compiled call (ScheduledContact.walk_plan:
        tick_kernels.walk_plan, their operations, the same bits), into plans made once."""
        wrench = tick.input("foot_wrench")
        plan = tick.input("plan") if self.plan_config is not None else None
        if plan is not None:
            com_x = self._com_ref
            com_x[0], com_x[1], com_x[2] = plan_com_reference(plan, tick.t, *self._plan_args)
        else:
            com_x = tick.input("com_reference")
        key = self.contact.walk_plan(
            tick, wrench, self._com_ref if com_x is None else com_x, com_x is not None,
            self.builder.workspace,
        )  # fmt: skip
        if key == 0:  # supported: the soles' caps (inf: none)
            caps = self._supported_caps
            caps[LEFT], caps[RIGHT] = self.contact.supported_caps()
        return self._plans[key]

    def solve(self, tick: Tick, plan: Plan, warm: np.ndarray):
        return self.qp.solve(tick.snap, plan.problem, warm)

    def tracked_name(self, output_name: str) -> str:
        return swing_tracked_name(output_name)
