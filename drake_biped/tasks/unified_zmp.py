"""ZMP walking with the unified QP of eq. 37: the task plans the COM and controls in one QP."""

import dataclasses
import math

import numpy as np

from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.contact_mode import ContactSwitchConfig
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.unified_qp import UnifiedQp
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm_mpc_problem import MpcConfig
from drake_biped.tasks.base import Plan, Task, Tick
from drake_biped.tasks.stand import COM_MEMORY, capture_com
from drake_biped.tasks.zmp_tracking import (
    CONTACT_MEMORY,
    WRENCH_INPUT,
    ZMP_TRACKED,
    LipmConfig,
    ScheduledContact,
    swing_tracked_name,
)

_COM_X = ZMP_TRACKED.index("com_x")


@dataclasses.dataclass
class UnifiedZmpWalking:
    """Walk with the unified QP of eq. 37, planning and control in one QP every tick
    (tasks/unified_zmp.py)."""

    gait: GaitConfig = dataclasses.field(default_factory=GaitConfig)
    mpc: LipmConfig = dataclasses.field(default_factory=LipmConfig)
    # which ZMP enters the synthesis equality (unified_qp.SYNTHESIS_ZMP)
    synthesis_zmp: str = "next_tick"
    # p [1/m] of L1 slacks on the MPC's equality rows (r = 0 or the terminal rows); None: hard
    # rows, the chapter's (unified_qp.py; a study option: diagrams/studies/unified_infeasibility.py)
    capture_penalty: float | None = None
    # re-plan every tick on the MPC's sample grid, the first sample ending at the next grid point
    # (unified_qp.py, "On the sample grid"); false: the samples at t + k dT (the chapter's)
    mpc_on_grid: bool = False
    # on the grid, the shortest first sample [s] (a shorter one merged with the next); None: half
    # a control tick (unified_qp.UnifiedQp's grid_min_first)
    mpc_grid_min_first: float | None = None
    switching: ContactSwitchConfig = dataclasses.field(default_factory=ContactSwitchConfig)


class UnifiedZmpTask(Task):
    """The unified QP of eq. 37 (unified_qp.py): every tick it plans the COM with the LIPM-MPC
    and computes the torques of the RES-CLF-QP in one QP over [u; U; delta], tied by the
    synthesis equality (the full model's COM x acceleration equals the LIPM's).

    CLF outputs: COM z (held at its initial height), torso pitch (0) and, in single support,
    the swing sole's x, z and pitch; COM x is not tracked (the chapter's first change), the MPC
    plans it, and `output_tracking` reports it inactive (actual: the full model's, desired: the
    LIPM's). The MPC starts from the full model's COM position and velocity and the LIPM's own
    ZMP x_z0, which lives in memory, time-stamped and moving at the last solution's U_0 (the
    chapter's third change: no ZMP feedback). On a failed solve (solver status, NaN, or the
    MPC's ZMP outside its bounds) the references hold and the LIPM's ZMP moves on at its last
    rate.

    - foot_wrench: as ZmpTrackingTask.
    - zmp_reference: [x_z, lo, hi] [m]: the synthesis ZMP the full model is asked to realize
      and the schedule's support interval now.
    - com_reference: the LIPM now, [x_c [m], xdot_c [m/s], xddot_c [m/s^2]]; x_c and xdot_c are
      the full model's (the MPC's initial state), xddot_c = omega^2 (x_c - x_z).

    Args:
        schedule: the walk.
        mpc_config: the LIPM-MPC's parameters (its own `solver` is not used).
        switching: the contact-switching thresholds.
        synthesis_zmp: which x_z enters the synthesis equality (unified_qp.SYNTHESIS_ZMP).
        capture_penalty: the MPC's equality rows priced, not hard (UnifiedQp); None: hard.
        mpc_on_grid: the MPC re-planned on its sample grid (UnifiedQp's on_grid).
        mpc_grid_min_first: its shortest first sample [s] (UnifiedQp's grid_min_first).
    """

    tracked = ZMP_TRACKED
    inputs = (WRENCH_INPUT,)
    memory = (
        *COM_MEMORY,
        # The LIPM's ZMP, the MPC's own state: x_z [m] at time lipm_time [s], moving at U_0
        # [m/s] since (the last solution's), so x_z0 = lipm_zmp + (t - lipm_time) lipm_rate at
        # any tick; NaN until the first tick.
        ("lipm_zmp", np.nan),
        ("lipm_rate", 0.0),
        ("lipm_time", np.nan),
        *CONTACT_MEMORY,
    )
    outputs = (("zmp_reference", 3), ("com_reference", 3))

    def __init__(
        self,
        schedule: GaitSchedule,
        mpc_config: MpcConfig,
        switching: ContactSwitchConfig | None = None,
        synthesis_zmp: str = "next_tick",
        capture_penalty: float | None = None,
        mpc_on_grid: bool = False,
        mpc_grid_min_first: float | None = None,
    ):
        self.schedule, self.mpc_config = schedule, mpc_config
        self.mpc_on_grid, self.mpc_grid_min_first = mpc_on_grid, mpc_grid_min_first
        self.switching = switching or ContactSwitchConfig()
        self.synthesis_zmp = synthesis_zmp
        self.capture_penalty = capture_penalty

    def build(self, robot: RobotModel, config: ClfQpConfig, period: float) -> int:
        self.robot = robot
        self.builder = OutputBuilder(robot)  # reset every tick
        self.contact = ScheduledContact(self.schedule, self.switching, robot, config)
        self.qp = UnifiedQp(
            config,
            robot.B,
            self.mpc_config,
            self.schedule,
            period,
            self.synthesis_zmp,
            torque_limits=robot.torque_limits(config.torque_limit),
            capture_penalty=self.capture_penalty,
            on_grid=self.mpc_on_grid,
            grid_min_first=self.mpc_grid_min_first,
        )
        # The LIPM's memory slots, looked up once (the tick reads and writes them directly).
        self._lipm = tuple(self._memory_index[n] for n in ("lipm_zmp", "lipm_rate", "lipm_time"))
        return self.qp.num_vars

    def lipm_zmp(self, tick: Tick) -> float:
        """x_z0 now [m]: the LIPM's ZMP moves at its last U_0 between solutions."""
        memory, (zmp, rate, t0) = tick.memory, self._lipm
        return float(memory[zmp] + (tick.t - memory[t0]) * memory[rate])

    def plan(self, tick: Tick) -> Plan:
        _, z0 = capture_com(self, tick)
        if math.isnan(self.mem(tick, "lipm_zmp")):  # the LIPM starts at rest under the COM
            self.set_mem(tick, "lipm_zmp", tick.snap.com[0])
            self.set_mem(tick, "lipm_time", tick.t)
        decision = self.contact.decide(self, tick)
        outputs = (
            self.builder.com_torso_sole(  # COM z alone (target_x None): eq. 37's x is the MPC's
                tick.snap,
                None,
                (z0, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                decision.swing,
                self.contact.swing_target(tick.t, decision),
            )
        )
        problem = ClfProblem(decision.stance, outputs, decision.fz_max)
        data = {"decision": decision, "zmp_state": self.lipm_zmp(tick)}
        return Plan(problem, late=decision.late, data=data)

    def solve(self, tick: Tick, plan: Plan, warm: np.ndarray):
        return self.qp.solve(tick.snap, plan.problem, tick.t, plan.data["zmp_state"], warm)

    def update(self, tick: Tick, plan: Plan, solution, tracking: np.ndarray) -> None:
        if solution.ok:
            # x_z0 + h U_0 = solution.next_zmp_state at the next tick, the synthesis ZMP's time.
            memory, (zmp, rate, t0) = tick.memory, self._lipm
            memory[zmp], memory[rate], memory[t0] = plan.data["zmp_state"], solution.U[0], tick.t
            lo, hi = self.schedule.zmp_bounds(tick.t)
            out = tick.outputs["zmp_reference"]
            out[0], out[1], out[2] = solution.zmp, lo, hi
            x0 = solution.x0  # the MPC's initial state (solution.mpc would build its problem)
            out = tick.outputs["com_reference"]
            out[0], out[1], out[2] = x0[0], x0[1], solution.lipm_accel
        # else: the references hold, the LIPM's ZMP keeps its last rate.
        self.contact.remember(self, tick, plan.data["decision"])
        k = len(self.tracked)
        # COM x is planned, not tracked: report the full model's and the LIPM's, inactive.
        tracking[_COM_X] = tick.snap.com[0]
        tracking[k + _COM_X] = tick.outputs["com_reference"][0]

    def tracked_name(self, output_name: str) -> str:
        return swing_tracked_name(output_name)
