"""Standing in double support: the COM held where it started, the torso upright."""

import dataclasses
import math

import numpy as np

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.control.tick_kernels import stand_plan
from drake_biped.tasks.base import Plan, Task, Tick

STAND_TRACKED = ("com_x", "com_z", "torso_pitch")


@dataclasses.dataclass
class Stand:
    """Stand in double support, the COM held where it started (tasks/stand.py)."""


COM_MEMORY = (("com0_x", np.nan), ("com0_z", np.nan))  # the COM at the first tick [m]


def capture_com(task: Task, tick: Tick) -> tuple[float, float]:
    """The COM at the first tick, kept in the task's memory (COM_MEMORY), (x, z) [m]."""
    x0 = task.mem(tick, "com0_x")
    if math.isnan(x0):  # a Python float: math's test costs a tenth of numpy's
        x0, z0 = tick.snap.com
        task.set_mem(tick, "com0_x", x0)
        task.set_mem(tick, "com0_z", z0)
        return float(x0), float(z0)
    return x0, task.mem(tick, "com0_z")


def check_memory_slots(task: Task, slots: int) -> None:
    """Raises unless the task's memory starts with the `slots` entries the compiled plans write
    (tick_kernels.MEM_COM_X ... MEM_TOUCHDOWN: COM_MEMORY, then for a walk the contact
    decision's confirmed step and touchdown time)."""
    names = [name for name, _ in task.memory][:slots]
    expected = ["com0_x", "com0_z", "confirmed_step", "touchdown_time"][:slots]
    if names != expected:
        raise ValueError(f"{type(task).__name__}: memory {names} does not start with {expected}")


class StandTask(Task):
    """Tracks COM x and z (held at their values at the first tick) and the torso's pitch (0)
    with both soles supporting: the RES-CLF-QP of eqs. 31-35 in double support."""

    tracked = STAND_TRACKED
    memory = COM_MEMORY

    def build(self, robot: RobotModel, config: ClfQpConfig, period: float) -> int:
        self.robot = robot
        self.builder = OutputBuilder(robot)  # reset every tick
        self.qp = ClfQp(
            config, robot.B, {BOTH: 3}, torque_limits=robot.torque_limits(config.torque_limit)
        )
        check_memory_slots(self, 2)
        self._plan = Plan(ClfProblem(BOTH, self.builder.standard_stack(True, None)))  # once
        return self.qp.layout.size

    def plan(self, tick: Tick) -> Plan:
        """capture_com and the outputs (OutputBuilder.com_torso_sole) in one compiled call
        (tick_kernels.stand_plan: their operations, the same bits), into the plan made once."""
        s = tick.snap
        stand_plan(
            s.com, s.J_com, s.com_Jdot_v, s.torso_pitch, s.v, tick.memory, self.builder.workspace
        )
        return self._plan

    def solve(self, tick: Tick, plan: Plan, warm: np.ndarray):
        return self.qp.solve(tick.snap, plan.problem, warm)
