"""Human-inspired walking: the RES-CLF-QP tracks the outputs of eq. (50) on a PHZD gait.

Tracked (human_inspired/outputs.py): y1 = p_hip_dot - v_hip (relative degree one) and the five
y2 = y2^a(q) - y2^d(tau(q), alpha) (relative degree two) with tau(q) = (p_hip(q) - p_hip^+) /
v_hip, p_hip the linearized hip over the stance ankle. The mixed-relative-degree RES-CLF of
eqs. (5-7) (control/clf.py) in the CLF-QP of the ZMP half (torque, friction, normal-force and
sole-ZMP rows, control/clf_qp.py), one supporting sole: the stance's.

No reset map runs: the plant's contact does the impacts. The stance leg switches when the
measured normal force on the swing sole (FootWrenchSensor) exceeds `contact_force` after
`early_fraction` of the gait's step time, once the swing sole has been off the ground (below
`contact_force`) since the last switch; tau then restarts from the new stance ankle (it is a
function of the state and the stance leg). Past the step time the targets hold their guard
values (a late touchdown waits with the swing foot where the gait lands it).

CLF-K-QP (eqs. 55-61): with `angular_momentum` set, the same QP gets one more CLF block,
control/angular_momentum.AngularMomentumClf, that drives the centroidal angular momentum k
(eqs. 38-46, CentroidalMomentumMatrix) to R, the momentum of the ideal state on the partial zero
dynamics surface (eq. 51) at the current tau (eq. 46 at that state, the chapter's "ideal
states from the PHZD surface"), with its own slack delta_2. R(tau) is tabulated once in build
with the ideal states and interpolated with dR/dtau; R_dot = dR/dtau tau_dot. Both
variants report k and R (ports centroidal_momentum, desired_momentum).
"""

import dataclasses
from pathlib import Path

import numpy as np

from drake_biped.control.angular_momentum import (
    AngularMomentumClf,
    AngularMomentumRegulation,
    CentroidalMomentumMatrix,
    Momentum,
    MomentumTarget,
)
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.outputs import OutputStack, Phase
from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired import compiled
from drake_biped.human_inspired.cwf import CwfWithDerivatives
from drake_biped.human_inspired.gait_file import GAITS_DIR, Gait, load_gait
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.impact import impact_map
from drake_biped.human_inspired.outputs import OUTPUT_NAMES, HumanOutputs, other_leg
from drake_biped.model_params import LEGS
from drake_biped.tasks.base import Plan, Task, Tick

REPO_ROOT = GAITS_DIR.parents[1]
HUMAN_TRACKED = ("hip_velocity", *OUTPUT_NAMES)
# walking_state port: the phase, the stance leg (index in LEGS), steps taken, last touchdown
WALKING_STATE = ("tau", "stance", "steps", "touchdown_time")
IDEAL_SAMPLES = 2001  # phases of the ideal_state table over one step


@dataclasses.dataclass
class HumanSwitching:
    """When the swing foot's touchdown is confirmed."""

    contact_force: float = 50.0  # measured swing-sole Fz above which it has landed [N]
    early_fraction: float = 0.5  # a touchdown counts after this fraction of the step time

    def __post_init__(self):
        if not self.contact_force > 0:
            raise ValueError("HumanSwitching.contact_force must be positive")
        if not 0 < self.early_fraction < 1:
            raise ValueError("HumanSwitching.early_fraction must be in (0, 1)")


@dataclasses.dataclass
class HumanWalking:
    """Walk a PHZD gait with the human-inspired RES-CLF-QP (tasks/human_walking.py), from the
    gait's periodic orbit (its post-impact state)."""

    gait: str = "models/gaits/amber3_human.yaml"  # gait file, relative to the repository
    switching: HumanSwitching = dataclasses.field(default_factory=HumanSwitching)
    zmp_margin: float = 0.01  # the QP's sole ZMP stays this far inside heel and toe [m]
    # CLF-K-QP (eqs. 55-61): regulate the centroidal angular momentum to the ideal state's;
    # None (absent): the plain human-inspired CLF-QP
    angular_momentum: AngularMomentumRegulation | None = None


def gait_path(path: str) -> Path:
    p = Path(path)
    return p if p.is_absolute() else REPO_ROOT / p


def load_task_gait(task: HumanWalking, model: str) -> Gait:
    """The task's gait, checked against the model (GaitModelError otherwise)."""
    return load_gait(gait_path(task.gait), model)


def periodic_orbit_state(robot: RobotModel, gait: Gait) -> np.ndarray:
    """x+ of the gait: its guard state through the flat-foot plastic impact and the relabelling
    (impact.py), stance `gait.stance` flat at x = 0, on the surface of eq. (51) when the gait's
    PHZD residual is small."""
    outputs = HumanOutputs(read_geometry(gait.model), robot.indices)
    params = gait.params
    guard = outputs.surface_state(gait.step_time, params.v_hip, gait.stance, params)
    post, _ = impact_map(robot, np.concatenate([guard.q, guard.v]), other_leg(gait.stance))
    return _stance_at_origin(robot, post, gait.stance)  # the landed sole, now the stance


def _stance_at_origin(robot: RobotModel, state: np.ndarray, stance: str) -> np.ndarray:
    snap = robot.evaluate(state)
    state = state.copy()
    state[robot.indices.base_x] -= snap.soles[stance].pose[0]
    return state


class HumanWalkingTask(Task):
    """Tracks hip velocity and the five CWF outputs of `gait`, switching the stance on a
    confirmed touchdown.

    - foot_wrench: measured [Fx, Fz, My] of the left and right soles (FootWrenchSensor).
    - phase: tau [s] (the push injector's phase; registry `phase_output`).
    - walking_state: WALKING_STATE.
    - ideal_state: the state on the surface (eq. 51) at the current tau with the hip at v_hip
      and the stance sole where it is (outputs.surface_state, from a table made in build),
      (q, v).
    - centroidal_momentum: the measured (k [N m s] about the COM along +y, L_x, L_z [N s]),
      eqs. 46, 53.
    - desired_momentum: (R [N m s], R_dot [N m]): k of the ideal state at tau and its rate.
    - momentum_clf: the CLF-K's (V_k [(N m s)^2], delta_2 [(N m s)^2/s]) of the tick's
      solution (zeros without the CLF-K block).

    Args:
        gait: the PHZD gait (gait_file.Gait) of the controller's model.
        switching: the touchdown thresholds.
        zmp_margin: how far inside heel and toe the QP keeps each sole's ZMP [m].
        angular_momentum: the CLF-K's gains (CLF-K-QP), or None (CLF-QP).
    """

    tracked = HUMAN_TRACKED
    inputs = (("foot_wrench", 3 * len(LEGS)),)
    # swing_lifted: the swing sole has been below contact_force since the last switch
    memory = (("stance", 0.0), ("steps", 0.0), ("touchdown_time", 0.0), ("swing_lifted", 1.0))

    def __init__(
        self,
        gait: Gait,
        switching: "HumanSwitching | None" = None,
        zmp_margin=0.01,
        angular_momentum: AngularMomentumRegulation | None = None,
    ):
        self.gait = gait
        self.regulation = angular_momentum
        self.params = gait.params
        self.switching = switching or HumanSwitching()
        self.zmp_margin = zmp_margin
        self.memory = (("stance", float(LEGS.index(gait.stance))), *self.memory[1:])

    def build(self, robot: RobotModel, config: ClfQpConfig, period: float) -> int:
        self.robot = robot
        compiled.load()
        nv, nx = robot.nv, robot.indices.nq + robot.indices.nv
        self.outputs = (
            ("phase", 1),
            ("walking_state", len(WALKING_STATE)),
            ("ideal_state", nx),
            ("centroidal_momentum", 3),
            ("desired_momentum", 2),
            ("momentum_clf", 2),
        )
        self.momentum = CentroidalMomentumMatrix(robot)
        terms = ()
        if self.regulation is not None:
            reg = self.regulation
            terms = (AngularMomentumClf(self.momentum, reg.rate, reg.relaxation_weight),)
        geometry = read_geometry(self.gait.model)
        self.human = HumanOutputs(geometry, robot.indices)
        self._cwf = CwfWithDerivatives(self.params.alpha)
        # Per stance, once: c_p, tau's row c_p / v_hip and C2 (constant; the tick reads them)
        h, v_hip = self.human, self.params.v_hip
        self._rows = {
            leg: np.vstack([h.hip_row(leg), h.hip_row(leg) / v_hip, h.actual_rows(leg)])
            for leg in LEGS
        }
        # Past the step time the targets hold their guard values: (y_d(T), 0, 0), once.
        self._guard = self._cwf(self.gait.step_time)[0]
        # The tick's stack, momentum and target: arrays and objects made once, filled in place
        # every tick (valid until the next; a stack is the same for either stance). Their
        # arrays are views of one workspace, which the tick's one compiled call fills
        # (compiled.plan_tick); the momentum's A_l is the tick's snapshot's M[:2] (set each
        # tick: None until the first). The tick writes the ideal state straight into its port.
        self._work, w = compiled.plan_workspace(len(HUMAN_TRACKED), nv)
        self._stack = OutputStack(
            list(HUMAN_TRACKED), 1, w["y"], w["y_d"], w["eta"], w["J"], w["bias"]
        )
        self._momentum = Momentum(0.0, w["A_k"], 0.0, w["L"], None, w["bias_l"])
        self._target = MomentumTarget(0.0, 0.0, self._momentum)
        self._ideal_x = np.empty(nx)  # the ideal state desired_momentum fills (not the tick)
        self._base_x = robot.indices.base_x
        sole = (-geometry.heel + self.zmp_margin, geometry.toe - self.zmp_margin)
        modes = {(leg,): (1, len(OUTPUT_NAMES)) for leg in LEGS}
        limits = robot.torque_limits(config.torque_limit)
        self.qp = ClfQp(config, robot.B, modes, terms, torque_limits=limits, zmp_bounds=sole)
        targets = {AngularMomentumClf.slack: self._target} if self.regulation is not None else {}
        self._problems = {leg: ClfProblem((leg,), self._stack, targets=targets) for leg in LEGS}
        # The ideal states over the step, once (interpolated each tick: surface_state per tick
        # cost more than the QP's solve), stance sole at x = 0.
        self._ideal_tau = np.linspace(0.0, self.gait.step_time, IDEAL_SAMPLES)
        self._ideal = {}
        for leg in LEGS:
            q, v, _ = self.human.surface_states(
                self._ideal_tau, self.params.v_hip, leg, self.params
            )
            self._ideal[leg] = np.hstack([q, v])
        # R(tau) and dR/dtau of the ideal states (eq. 46 at each; translation-invariant)
        self._R = {}
        for leg, table in self._ideal.items():
            R = np.array([self.momentum.evaluate(robot.evaluate(x)).k for x in table])
            self._R[leg] = np.vstack([R, np.gradient(R, self._ideal_tau)])
        # Per stance, plan_tick's constants in one array (the tables now views of it)
        p = self.params
        params = (p.p_hip_plus, p.v_hip, self.gait.step_time, *self.momentum.mg)
        coef = self._cwf.coefficients
        self._constants = {}
        for leg in LEGS:
            consts, dims, views = compiled.plan_constants(
                params, self._rows[leg], coef, self._guard, self._R[leg], self._ideal[leg],
                self._base_x,
            )  # fmt: skip
            self._constants[leg] = consts, dims
            self._R[leg], self._ideal[leg] = views["R"], views["ideal"]
        return self.qp.layout.size

    def stance(self, tick: Tick) -> str:
        return LEGS[int(self.mem(tick, "stance"))]

    def touchdown(self, tick: Tick, stance: str, tau: float) -> bool:
        """Whether the swing sole has landed: its measured Fz, late enough in the step, after it
        has lifted off. (A robot pushed far over its new stance foot has a large tau at once
        while the old stance sole still carries load: without the lift-off the stance would
        flip every tick; a quick recovery step still counts.)"""
        early = self.switching.early_fraction * self.gait.step_time
        if tau < early or not self.mem(tick, "swing_lifted"):
            return False  # (the port read only when it decides: two pybind calls)
        wrench = tick.input("foot_wrench")
        return (
            wrench is not None and self.swing_force(wrench, stance) > self.switching.contact_force
        )

    def swing_force(self, wrench: np.ndarray, stance: str) -> float:
        """The measured normal force on the swing sole [N]."""
        return float(wrench[3 * LEGS.index(other_leg(stance)) + 1])

    def phase(self, snap, stance: str) -> Phase:
        """tau(q) of eq. (50) over the stance ankle [s] (the tick's own comes from `stack`)."""
        c_p, J = self._rows[stance][:2]  # J = c_p / v_hip, constant
        return Phase(tau=self.params.tau(float(c_p @ snap.q)), J=J, Jdot_v=0)

    def plan(self, tick: Tick) -> Plan:
        """The stack, the momentum and its target (`stack`, `desired_momentum`) and the ports
        phase, ideal_state, centroidal_momentum and desired_momentum, at the stance after the
        touchdown test."""
        stance = self.stance(tick)
        tau = self._plan_at(tick, stance)
        switched = self.touchdown(tick, stance, tau)
        if switched:
            stance = other_leg(stance)
            tau = self._plan_at(tick, stance)  # tau from the new stance ankle
        data = {"stance": stance, "tau": tau, "switched": switched, "momentum": self._target}
        return Plan(self._problems[stance], data=data)

    def _plan_at(self, tick: Tick, stance: str) -> float:
        """`plan`'s numbers at `stance` in one compiled call (compiled.plan_tick: the stack as
        `_fill_stack`, the momentum and target as `_fill_target`, the ideal state and the
        momenta straight into the tick's ports); returns tau."""
        snap, out, h, target = tick.snap, tick.outputs, self._momentum, self._target
        consts, dims = self._constants[stance]
        tau, _, h.k, h.bias_k, target.R, target.R_dot = compiled.plan_tick(
            snap.q, snap.v, snap.M, snap.bias, snap.J_com, snap.com, consts, dims,
            snap.soles[stance].pose, self._work, out["phase"], out["ideal_state"],
            out["centroidal_momentum"], out["desired_momentum"],
        )  # fmt: skip
        h.A_l = snap.M[:2]
        return tau

    def desired_momentum(self, snap, stance: str, phase: Phase) -> MomentumTarget:
        """R and R_dot = dR/dtau tau_dot at the phase (held past the step time), with the
        measured momentum (the task's target object, refilled by each call and by the tick).
        The tests' oracle and the studies' path: the tick computes the same numbers in
        `_plan_at` (compiled.plan_tick), not here."""
        return self._fill_target(snap, stance, phase.tau, float(phase.J @ snap.v))

    def _fill_target(self, snap, stance: str, tau: float, tau_dot: float) -> MomentumTarget:
        """desired_momentum, with the ideal state at tau into `_ideal_x` (the oracle's path:
        the tick's is `_plan_at`)."""
        target = self._target
        self.momentum.evaluate(snap, out=self._momentum)
        target.R, target.R_dot = compiled.ideal_point(
            self._R[stance], self._ideal[stance], tau, tau_dot, self.gait.step_time,
            self._base_x, snap.soles[stance].pose[0], self._ideal_x,
        )  # fmt: skip
        return target

    def stack(self, snap, stance: str, phase: Phase) -> OutputStack:
        """The outputs of eq. (50) in error coordinates at the task's phase of `snap` (`phase`,
        which the stack computes again); past the step time the targets hold their guard
        values. The task's stack object, refilled by each call and by the tick. The tests'
        oracle and the studies' path: the tick fills the stack in `_plan_at`
        (compiled.plan_tick), not here."""
        self._fill_stack(snap, stance)
        return self._stack

    def _fill_stack(self, snap, stance: str) -> tuple[float, float]:
        """`stack` in one compiled call (compiled.phase_outputs); returns (tau, tau_dot). The
        oracle's path (`stack`): the tick's is `_plan_at`."""
        s, p = self._stack, self.params
        return compiled.phase_outputs(
            snap.q, snap.v, self._rows[stance], self._cwf.coefficients, self._guard,
            p.p_hip_plus, p.v_hip, self.gait.step_time, s.y, s.y_d, s.eta, s.J, s.bias,
        )  # fmt: skip

    def solve(self, tick: Tick, plan: Plan, warm: np.ndarray):
        return self.qp.solve(tick.snap, plan.problem, warm)

    def ideal_state(self, snap, stance: str, tau: float) -> np.ndarray:
        """The surface state at tau (clipped to the step) with the hip at v_hip and the stance
        sole at its x: outputs.surface_state, interpolated linearly between IDEAL_SAMPLES
        phases (within ~1e-5 of it); a new array."""
        x = np.empty_like(self._ideal_x)
        compiled.ideal_point(
            self._R[stance], self._ideal[stance], tau, 0.0, self.gait.step_time,
            self._base_x, snap.soles[stance].pose[0], x,
        )  # fmt: skip
        return x

    def update(self, tick: Tick, plan: Plan, solution, tracking: np.ndarray) -> None:
        stance, tau = plan.data["stance"], plan.data["tau"]
        if plan.data["switched"]:
            self.set_mem(tick, "stance", float(LEGS.index(stance)))
            self.set_mem(tick, "steps", self.mem(tick, "steps") + 1.0)
            self.set_mem(tick, "touchdown_time", tick.t)
            self.set_mem(tick, "swing_lifted", 0.0)
        elif not self.mem(tick, "swing_lifted"):  # lifted, it stays so until the next switch
            wrench = tick.input("foot_wrench")
            if (
                wrench is not None
                and self.swing_force(wrench, stance) < self.switching.contact_force
            ):
                self.set_mem(tick, "swing_lifted", 1.0)
        # Entry by entry: a tuple assigned to a slice costs an array conversion each. (The plan
        # wrote phase, ideal_state and the momenta.)
        out = tick.outputs
        state = out["walking_state"]
        state[0], state[1] = tau, LEGS.index(stance)
        state[2], state[3] = self.mem(tick, "steps"), self.mem(tick, "touchdown_time")
        slack = AngularMomentumClf.slack
        if slack in solution.values:
            clf = out["momentum_clf"]
            clf[0], clf[1] = solution.values[slack], solution.slacks[slack]


def make_human_walking(task: HumanWalking, model: str) -> HumanWalkingTask:
    """The task of a scenario's variant (raises ValueError for a gait of another model)."""
    dataclasses.replace(task.switching)  # its checks, on the loaded values
    if not task.zmp_margin >= 0:
        raise ValueError("task.zmp_margin must be >= 0")
    geometry = read_geometry(model)
    half_sole = 0.5 * (geometry.heel + geometry.toe)
    if not task.zmp_margin < half_sole:  # else the sole's ZMP bounds cross
        raise ValueError(
            f"task.zmp_margin must be below half the sole ({half_sole:.4f} m), "
            f"got {task.zmp_margin}"
        )
    if task.angular_momentum is not None:
        dataclasses.replace(task.angular_momentum)  # its checks, on the loaded values
    return HumanWalkingTask(
        load_task_gait(task, model), task.switching, task.zmp_margin, task.angular_momentum
    )


def orbit_start(task: HumanWalking, model: str, plant) -> np.ndarray:
    """The run's initial state: the gait's post-impact state (periodic_orbit_state), in the
    simulation plant's coordinates (the same model: the same order)."""
    robot = RobotModel(model)
    state = periodic_orbit_state(robot, load_task_gait(task, model))
    if state.size != plant.num_positions() + plant.num_velocities():
        raise ValueError("the gait's state does not fit the simulation plant")
    return state
