"""The PHZD gait optimization (eqs. 51-52) as a Drake MathematicalProgram.

Decision variables z = (alpha (5 x 5, row-major, cwf.py's sign), v_hip [m/s], step time T [s],
p_hip^+ [m]). The ideal gait of one step: tau runs from 0 to T with the hip at v_hip
(y1 = 0), every state on the partial zero dynamics surface PZ_alpha of eq. (51), so the joint
angles and velocities follow from inverting the output map (outputs.surface_state, stance sole
flat at x = 0) and the torques and the stance sole's wrench from inverse dynamics (the model is
fully actuated in single support: [B J^T] [u; lambda] = M vdot + H is square).

Cost: the desired outputs stay close to the human fit, compared at the same normalized phase
(the robot's step need not last as long as the human's), each output with its weight.

Constraints (each row named; infeasibility is reported with the names of the violated rows):
  path, at `path_samples` phases: torque within the model's effort limits, stance normal force
    above `min_normal_force` x weight, friction cone, CoP (ZMP) inside the sole less a margin,
    joint limits less a margin, swing heel and toe above `clearance` sin^2(pi tau / T);
  recovery (with `recovery_rate` r > 0), at the same phases: the torque and wrench rows again
    for the hip at the stage's post-impact ratio of v_hip accelerating at r v_hip per second
    (recovery_inverse_dynamics): the controller tracks a constant v_hip and must win back
    what the impact takes, and on the surface only the stance CoP can do that;
  guard S_R (tau = T): swing sole at height 0 and flat, heel, toe and sole descending, a step
    length of at least `min_step_length`;
  impact (impact.py): plastic flat-foot impact of the swing sole, its impulse inside the
    friction cone with its CoP inside the sole, the old stance foot (heel and toe) lifting;
  PHZD (eq. 52), after the impact and the relabelling: y2 = 0 and p_hip = p_hip^+ (6 position
    rows, which also make the gait periodic) and dy2/dt = 0 (5 velocity rows [rad/s],
    L_f y2 = 0 of eq. 51); the PHZD residual is the largest of these 11; and the hip
    keeping at least `min_hip_velocity_ratio` of v_hip (the impact loses part of it: PHZD
    covers the relative-degree-two outputs only; y1 is restored by the controller).

What the chapter leaves unsaid and is chosen here: the cost (distance to the human fit at the
same normalized phase), the impact model (plastic, flat foot, old stance foot free), the
path sampling, the margins, the hip velocity the impact must keep and the hip acceleration
the step must allow after it.

sole_limited_walk integrates the surface's zero dynamics (tau, tau_dot) with the hip driven
back to v_hip within the sole's CoP bounds: a prediction of the speed the CLF-QP walks at.

Gradients are exact: the same numpy code runs on AutoDiffXd scalars (autodiff.py) through the
plant's ToAutoDiffXd() copy, one derivative per variable. Central finite differences (h = 1e-6)
turned the 1e-13 rounding differences between two numpy/Drake builds into 1e-7 in the
Jacobian, enough to send SNOPT elsewhere.

How it is solved (optimize_staged): from the human fit, a cost-free solve with
config.feasibility_solver first finds a feasible point, then config.solver (SNOPT) solves the
full problem once per hip-velocity bound of `min_hip_velocity_ratio`, each warm-started from
the previous, to an optimality tolerance of 1e-6 (the design files) so that the last stage
ends close to its local optimum. The cost-free stage has no unique answer and is the sensitive one:
with exact gradients, SNOPT there reached different feasible points for set A in the two CI
environments and IPOPT did for set B; each design file names the solver that reached the
same point in both.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from drake_biped.control.robot_model import PLANAR_ROWS, RobotModel
from drake_biped.human_inspired.autodiff import solve, with_gradients
from drake_biped.human_inspired.cwf import cwf
from drake_biped.human_inspired.gait_file import Gait, GaitDesignConfig
from drake_biped.human_inspired.geometry import BipedGeometry, read_geometry
from drake_biped.human_inspired.human_data import HumanFit
from drake_biped.human_inspired.impact import plastic_impact, plastic_impact_terms, relabel
from drake_biped.human_inspired.outputs import (
    NUM_OUTPUTS,
    OUTPUT_NAMES,
    HumanOutputs,
    PhaseParams,
    other_leg,
)
from drake_biped.model_params import LEGS
from drake_biped.plant import JOINT_NAMES, SOLE_FRAMES

GRAVITY = 9.81  # [m/s^2]
NUM_ALPHA = NUM_OUTPUTS * 5
NUM_VARIABLES = NUM_ALPHA + 3
SOLVERS = ("snopt", "ipopt")


@dataclasses.dataclass
class GaitDesign:
    """A point z of the problem, unpacked."""

    alpha: np.ndarray  # (5, 5)
    v_hip: float  # [m/s]
    step_time: float  # [s]
    p_hip_plus: float  # [m]

    @property
    def params(self) -> PhaseParams:
        return PhaseParams(alpha=self.alpha, v_hip=self.v_hip, p_hip_plus=self.p_hip_plus)

    def pack(self) -> np.ndarray:
        return np.concatenate([self.alpha.ravel(), [self.v_hip, self.step_time, self.p_hip_plus]])

    @staticmethod
    def unpack(z: np.ndarray) -> GaitDesign:
        """Floats, or AutoDiffXd scalars for an AutoDiffXd z (exact gradients)."""
        z = np.asarray(z)
        scalar = (lambda x: x) if z.dtype == object else float
        return GaitDesign(
            alpha=z[:NUM_ALPHA].reshape(NUM_OUTPUTS, 5).copy(),
            v_hip=scalar(z[NUM_ALPHA]),
            step_time=scalar(z[NUM_ALPHA + 1]),
            p_hip_plus=scalar(z[NUM_ALPHA + 2]),
        )


@dataclasses.dataclass
class StepProfile:
    """The ideal step: states, inverse-dynamics torques and the stance sole's wrench."""

    tau: np.ndarray  # (N,) [s]
    q: np.ndarray  # (N, nq)
    v: np.ndarray  # (N, nv)
    u: np.ndarray  # (N, 6) [N m], JOINT_NAMES order
    wrench: np.ndarray  # (N, 3): F_x, F_z [N], M_y about +y [N m] at the stance sole point
    swing_heel_z: np.ndarray  # (N,) [m]
    swing_toe_z: np.ndarray  # (N,) [m]

    @property
    def cop(self) -> np.ndarray:
        """CoP x relative to the stance sole point [m]."""
        return -self.wrench[:, 2] / self.wrench[:, 1]


@dataclasses.dataclass
class ImpactSummary:
    pre: np.ndarray  # x- at the guard
    post: np.ndarray  # x+ after the impact and relabelling
    impulse: np.ndarray  # (F_x, F_z [N s], M_y [N m s]) at the landing sole
    step_length: float  # [m]
    hip_velocity_ratio: float  # p_hip_dot+ / v_hip


@dataclasses.dataclass
class SoleLimitedWalk:
    """PhzdProblem.sole_limited_walk: a step of the zero dynamics with the sole's CoP bounds."""

    step_time: float  # [s]
    speed_error: float  # mean hip speed over v_hip, less 1
    lowest_ratio: float  # lowest hip velocity over v_hip in the step


@dataclasses.dataclass
class _Sample:
    """One phase of the ideal step with the dynamics terms the constraints need."""

    tau: float
    q: np.ndarray
    v: np.ndarray
    vdot: np.ndarray
    M: np.ndarray
    bias: np.ndarray  # H of eq. (47): Coriolis minus gravity
    gravity: np.ndarray  # the generalized gravity force (bias = Coriolis - gravity)
    J: dict[str, np.ndarray]  # leg -> (3, nv) sole rows (vx, vz, wy)
    pose: dict[str, tuple[float, float, float]]  # leg -> sole (x, z, pitch)


class _Blocks:
    """Collects constraint rows block by block; names (a row per path sample `{k}`) only when
    asked, so the solver's evaluations format no strings."""

    def __init__(self, with_names: bool):
        self.with_names = with_names
        self.names: list[str] = []
        self._values, self._lower, self._upper = [], [], []

    def add(self, name: str, value, lower: float, upper: float, first: int = 0):
        value = np.atleast_1d(np.asarray(value))
        self._values.append(value)
        if self.with_names:
            self._lower.append(np.full(value.size, lower))
            self._upper.append(np.full(value.size, upper))
            if value.size == 1 and "{k}" not in name:
                self.names.append(name)
            else:
                self.names.extend(name.format(k=first + k) for k in range(value.size))

    def values(self) -> np.ndarray:
        return np.concatenate(self._values)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.concatenate(self._lower), np.concatenate(self._upper)


def violations(values, lower, upper) -> np.ndarray:
    """How far each value lies outside [lower, upper] (0 inside)."""
    values = np.asarray(values)
    return np.maximum(np.maximum(np.asarray(lower) - values, values - np.asarray(upper)), 0.0)


def _validate(config: GaitDesignConfig) -> None:
    problems = []
    for name in ("solver", "feasibility_solver"):
        if getattr(config, name) not in SOLVERS:
            problems.append(f"{name} {getattr(config, name)!r} is not one of {SOLVERS}")
    if config.stance not in LEGS:
        problems.append(f"stance {config.stance!r} is not one of {LEGS}")
    if not config.min_hip_velocity_ratio:
        problems.append("min_hip_velocity_ratio needs at least one stage")
    for name in ("v_hip_bounds", "step_time_bounds"):
        bounds = getattr(config, name)
        if len(bounds) != 2 or not 0 < bounds[0] <= bounds[1]:
            problems.append(f"{name} must be [low, high] with 0 < low <= high, got {bounds}")
    if config.path_samples < 3:
        problems.append(f"path_samples must be at least 3, got {config.path_samples}")
    if problems:
        raise ValueError("gait design: " + "; ".join(problems))


class PhzdProblem:
    """Evaluates the cost and the named constraints of the PHZD gait optimization.

    Args:
        model: the model file (package URL or path).
        human_alpha: (5, 5) CWF parameters of the human fit; human_step_time its step [s].
        config: the settings.
    """

    def __init__(self, model: str, human: HumanFit, config: GaitDesignConfig):
        _validate(config)
        self.config = config
        self.model = model
        self.geometry: BipedGeometry = read_geometry(model)
        self.robot = RobotModel(model)
        self.outputs = HumanOutputs(self.geometry, self.robot.indices)
        self.human = human
        self.human_alpha = human.alpha_array()
        self.human_step_time = human.step_time
        self.stance = config.stance
        self.swing = other_leg(config.stance)
        self.weight = self.geometry.mass * GRAVITY
        self.min_hip_velocity_ratio = config.min_hip_velocity_ratio[0]  # the stage's bound
        s = np.linspace(0.0, 1.0, config.cost_samples)
        self._cost_s = s
        self._human_outputs = cwf(self.human_alpha, self.human_step_time * s[:, None])  # (S, 5)
        self._weights = np.asarray(config.output_weights, dtype=float)
        if self._weights.shape != (NUM_OUTPUTS,):
            raise ValueError(f"output_weights needs {NUM_OUTPUTS} entries ({OUTPUT_NAMES})")
        # The plant in floats and in AutoDiffXd (exact gradients), each with its context.
        self._plants = {}
        for scalar, plant in ((float, self.robot.plant), (object, self.robot.plant.ToAutoDiffXd())):
            frames = {leg: plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS}
            self._plants[scalar] = (plant, plant.CreateDefaultContext(), frames)
        self._origin = np.zeros(3)
        self._foot_rows = {leg: self.outputs.foot_row(leg) for leg in LEGS}
        blocks = self._rows(self.initial_guess().pack(), _Blocks(with_names=True))
        self.names, self.lower, self.upper = blocks.names, *blocks.bounds()

    def initial_guess(self) -> GaitDesign:
        """The cold start: the human fit as it is (its CWFs, v_hip, step time and p_hip^+),
        so the first iterate is the human's motion on the robot's segment lengths."""
        h = self.human
        return GaitDesign(
            alpha=self.human_alpha.copy(),
            v_hip=float(np.clip(h.v_hip, *self.config.v_hip_bounds)),
            step_time=float(np.clip(h.step_time, *self.config.step_time_bounds)),
            p_hip_plus=h.p_hip_plus,
        )

    # --- cost ---------------------------------------------------------------------------------
    def cost(self, z: np.ndarray) -> float:
        d = GaitDesign.unpack(z)
        robot = cwf(d.alpha, d.step_time * self._cost_s[:, None])  # (S, 5)
        # Products, not ** 2: AutoDiffXd's pow has a 0/0 derivative at 0 (the human torso).
        error, v_error = robot - self._human_outputs, d.v_hip - self.human.v_hip
        shape = np.mean(error * error, axis=0) @ self._weights
        return shape + self.config.v_hip_weight * v_error * v_error

    # --- the ideal step ---------------------------------------------------------------------
    def _path(self, design: GaitDesign, n: int) -> list[_Sample]:
        """The ideal states at n phases from 0 to T, with the dynamics terms at each."""
        return self._samples(design, design.step_time * np.linspace(0.0, 1.0, n))

    def _samples(self, design: GaitDesign, taus: np.ndarray) -> list[_Sample]:
        n = len(taus)
        q, v, vdot = self.outputs.surface_states(taus, design.v_hip, self.stance, design.params)
        plant, ctx, frames = self._plants[object if q.dtype == object else float]
        world = plant.world_frame()
        samples = []
        for k in range(n):
            plant.SetPositionsAndVelocities(ctx, np.concatenate([q[k], v[k]]))
            gravity = plant.CalcGravityGeneralizedForces(ctx)
            J, pose = {}, {}
            for leg, frame in frames.items():
                J[leg] = plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, frame, self._origin, world, world
                )[PLANAR_ROWS]
                p = plant.CalcPointsPositions(ctx, frame, self._origin, world)[:, 0]
                pose[leg] = (p[0], p[2], self._foot_rows[leg] @ q[k])
            samples.append(
                _Sample(
                    tau=taus[k],
                    q=q[k],
                    v=v[k],
                    vdot=vdot[k],
                    M=plant.CalcMassMatrix(ctx),
                    bias=plant.CalcBiasTerm(ctx) - gravity,
                    gravity=gravity,
                    J=J,
                    pose=pose,
                )
            )
        return samples

    def inverse_dynamics(self, sample: _Sample) -> tuple[np.ndarray, np.ndarray]:
        """(u, stance wrench (F_x, F_z, M_y)) with M vdot + H = B u + J_st^T lambda."""
        A = np.hstack([self.robot.B, sample.J[self.stance].T])
        solution = solve(A, sample.M @ sample.vdot + sample.bias)
        nu = self.robot.B.shape[1]
        return solution[:nu], solution[nu:]

    def recovery_inverse_dynamics(
        self, sample: _Sample, ratio, rate
    ) -> tuple[np.ndarray, np.ndarray]:
        """inverse_dynamics at the sample's configuration on the surface with the hip at
        `ratio` x v_hip and accelerating at `rate` x v_hip per second: on PZ_alpha every
        velocity scales with tau_dot = ratio and vdot = ratio^2 vdot_ideal + rate v_ideal
        (outputs.surface_states with p_hip_dot = ratio v_hip, p_hip_ddot = rate v_hip), and the
        Coriolis term with ratio^2."""
        ratio2 = ratio * ratio
        vdot = ratio2 * sample.vdot + rate * sample.v
        bias = ratio2 * (sample.bias + sample.gravity) - sample.gravity
        A = np.hstack([self.robot.B, sample.J[self.stance].T])
        solution = solve(A, sample.M @ vdot + bias)
        nu = self.robot.B.shape[1]
        return solution[:nu], solution[nu:]

    def _corner_heights(self, sample: _Sample, leg: str) -> tuple[float, float]:
        _, z, pitch = sample.pose[leg]
        return z - self.geometry.heel * np.sin(pitch), z + self.geometry.toe * np.sin(pitch)

    def _corner_vz(self, sole_velocity: np.ndarray) -> np.ndarray:
        """(sole, heel, toe) vertical velocities of a flat sole with velocity (vx, vz, wy)."""
        vz, pitch_rate = sole_velocity[1], -sole_velocity[2]
        return np.array(
            [vz, vz - self.geometry.heel * pitch_rate, vz + self.geometry.toe * pitch_rate]
        )

    def step_profile(self, design: GaitDesign, samples: int | None = None) -> StepProfile:
        path = self._path(design, samples or self.config.path_samples)
        uw = [self.inverse_dynamics(s) for s in path]
        corners = np.array([self._corner_heights(s, self.swing) for s in path])
        return StepProfile(
            tau=np.array([s.tau for s in path]),
            q=np.array([s.q for s in path]),
            v=np.array([s.v for s in path]),
            u=np.array([u for u, _ in uw]),
            wrench=np.array([w for _, w in uw]),
            swing_heel_z=corners[:, 0],
            swing_toe_z=corners[:, 1],
        )

    def sole_limited_walk(
        self, design: GaitDesign, zmp_margin: float, gain: float = 50.0, dt: float = 0.002
    ) -> SoleLimitedWalk:
        """The zero dynamics on PZ_alpha when only the sole limits the hip: tau_dot = s, the hip
        driven back to v_hip (s = 1) at `gain` [1/s] with its acceleration clipped to what the
        stance CoP allows between heel and toe less `zmp_margin` (the CLF-QP's sole rows; the
        wrench is affine in the acceleration: recovery_inverse_dynamics). Each step starts
        from the impact's hip velocity ratio times the previous step's guard speed; the third
        step is reported (a fixed point from the second on, measured)."""
        g, ratio = self.geometry, self.impact(design).hip_velocity_ratio
        heel, toe = -g.heel + zmp_margin, g.toe - zmp_margin
        s, walk = ratio, None
        for _ in range(3):
            tau, t, lowest = 0.0, 0.0, s
            while tau < design.step_time:
                sample = self._samples(design, np.array([tau]))[0]
                w0 = self.recovery_inverse_dynamics(sample, s, 0.0)[1]
                w1 = self.recovery_inverse_dynamics(sample, s, 1.0)[1] - w0
                low, high = -np.inf, np.inf
                for c0, c1 in (  # CoP >= heel and <= toe, each affine in the acceleration a
                    (-w0[2] - heel * w0[1], -w1[2] - heel * w1[1]),
                    (w0[2] + toe * w0[1], w1[2] + toe * w1[1]),
                ):
                    if c1 > 0:
                        low = max(low, -c0 / c1)
                    elif c1 < 0:
                        high = min(high, -c0 / c1)
                a = min(max(gain * (1.0 - s), low), high)
                s = max(s + a * dt, 1e-3)
                tau, t, lowest = tau + s * dt, t + dt, min(lowest, s)
            walk = SoleLimitedWalk(
                step_time=t, speed_error=design.step_time / t - 1.0, lowest_ratio=float(lowest)
            )
            s *= ratio
        return walk

    def impact(self, design: GaitDesign) -> ImpactSummary:
        guard = self._guard(design)
        pre = np.concatenate([guard.q, guard.v])
        result = plastic_impact(self.robot, pre, self.swing)
        post = relabel(np.concatenate([guard.q, result.v_plus]), self.robot.indices)
        nq = self.robot.indices.nq
        hip_rate = self.outputs.hip_row(self.stance) @ post[nq:]
        return ImpactSummary(
            pre=pre,
            post=post,
            impulse=result.impulse,
            step_length=float(guard.pose[self.swing][0] - guard.pose[self.stance][0]),
            hip_velocity_ratio=float(hip_rate / design.v_hip),
        )

    def _guard(self, design: GaitDesign) -> _Sample:
        return self._path(design, self.config.path_samples)[-1]

    # --- constraints --------------------------------------------------------------------------
    def _wrench_block(self, blocks, tag: str, w: np.ndarray, scale: float, min_fz: float):
        """Normal force, friction cone and CoP inside the sole for wrenches (n, 3) of
        (F_x, F_z, M_y)."""
        cfg, g = self.config, self.geometry
        fx, fz, my = (np.atleast_2d(w) / scale).T
        for name, value in (
            ("normal_force", fz - min_fz),
            ("friction_forward", cfg.friction * fz - fx),
            ("friction_backward", cfg.friction * fz + fx),
            ("cop_heel", -my + (g.heel - cfg.cop_margin) * fz),
            ("cop_toe", my + (g.toe - cfg.cop_margin) * fz),
        ):
            blocks.add(tag.format(name=name), value, 0.0, np.inf)

    def _rows(self, z: np.ndarray, blocks: _Blocks):
        cfg, g, idx = self.config, self.geometry, self.robot.indices
        design = GaitDesign.unpack(z)
        n = cfg.path_samples
        path = self._path(design, n)
        uw = [self.inverse_dynamics(s) for s in path]
        u = np.array([x for x, _ in uw])  # (n, 6)
        w = np.array([x for _, x in uw])  # (n, 3)
        limit = cfg.torque_fraction * g.torque_limit
        for j, name in enumerate(JOINT_NAMES):
            blocks.add(f"torque[{name}]@{{k}}", u[:, j] / limit[j], -1.0, 1.0)
        self._wrench_block(blocks, "stance_{name}@{{k}}", w, self.weight, cfg.min_normal_force)
        if cfg.recovery_rate > 0:  # the hip can win back what the impact takes
            r = self.min_hip_velocity_ratio
            uw_r = [self.recovery_inverse_dynamics(s, r, cfg.recovery_rate) for s in path]
            u_r = np.array([x for x, _ in uw_r])
            for j, name in enumerate(JOINT_NAMES):
                blocks.add(f"recovery_torque[{name}]@{{k}}", u_r[:, j] / limit[j], -1.0, 1.0)
            w_r = np.array([x for _, x in uw_r])
            self._wrench_block(
                blocks, "recovery_{name}@{{k}}", w_r, self.weight, cfg.min_normal_force
            )
        q = np.array([s.q for s in path])
        lower, upper = g.joint_lower + cfg.joint_margin, g.joint_upper - cfg.joint_margin
        for j, name in enumerate(JOINT_NAMES):
            blocks.add(f"joint_limit[{name}]@{{k}}", q[:, idx.joint_q[j]], lower[j], upper[j])
        inner = np.arange(1, n - 1)
        floor = cfg.clearance * np.sin(np.pi * inner / (n - 1)) ** 2
        corners = np.array([self._corner_heights(path[k], self.swing) for k in inner])
        blocks.add("clearance_heel@{k}", corners[:, 0] - floor, 0.0, np.inf, first=1)
        blocks.add("clearance_toe@{k}", corners[:, 1] - floor, 0.0, np.inf, first=1)
        # The guard S_R at tau = T.
        guard = path[-1]
        _, height, pitch = guard.pose[self.swing]
        blocks.add("guard_swing_height", height, 0.0, 0.0)
        blocks.add("guard_swing_flat", pitch, 0.0, 0.0)
        descent = self._corner_vz(guard.J[self.swing] @ guard.v)
        for name, vz in zip(("sole", "heel", "toe"), descent, strict=True):
            blocks.add(f"guard_descent_{name}", vz, -np.inf, -cfg.min_guard_descent)
        step = guard.pose[self.swing][0] - guard.pose[self.stance][0]
        blocks.add("guard_step_length", step - cfg.min_step_length, 0.0, np.inf)
        # The impact Delta_R and the PHZD conditions (eq. 52) after relabelling.
        result = plastic_impact_terms(guard.M, guard.J[self.swing], guard.v)
        self._wrench_block(blocks, "impact_{name}", result.impulse, g.mass * 1.0, 0.0)
        lift = self._corner_vz(guard.J[self.stance] @ result.v_plus)
        for name, vz in zip(("sole", "heel", "toe"), lift, strict=True):
            blocks.add(f"impact_lift_off_{name}", vz, 0.0, np.inf)
        post = relabel(np.concatenate([guard.q, result.v_plus]), idx)
        q_plus, v_plus = post[: idx.nq], post[idx.nq :]
        out = self.outputs.evaluate(q_plus, v_plus, self.stance, design.params)
        blocks.add("phzd_hip_position", out.tau * design.v_hip, 0.0, 0.0)
        for i, name in enumerate(OUTPUT_NAMES):
            blocks.add(f"phzd_y2[{name}]", out.y2[i], 0.0, 0.0)
        y2_dot = out.J2 @ v_plus  # [rad/s] (eq. 51: L_f y2 = 0)
        for i, name in enumerate(OUTPUT_NAMES):
            blocks.add(f"phzd_y2_dot[{name}]", y2_dot[i], 0.0, 0.0)
        ratio = (out.y1 + design.v_hip) / design.v_hip
        blocks.add("impact_hip_velocity_ratio", ratio - self.min_hip_velocity_ratio, 0.0, np.inf)
        return blocks

    def constraint_values(self, z: np.ndarray) -> np.ndarray:
        return self._rows(z, _Blocks(with_names=False)).values()

    def residuals(self, z: np.ndarray) -> np.ndarray:
        """How far each row is outside its bounds (0 where satisfied)."""
        return violations(self.constraint_values(z), self.lower, self.upper)

    def phzd_residual(self, z: np.ndarray) -> float:
        values = self.constraint_values(z)
        phzd = [i for i, name in enumerate(self.names) if name.startswith("phzd_")]
        return float(np.max(np.abs(values[phzd])))

    def violated(self, z: np.ndarray, tolerance: float) -> list[tuple[str, float]]:
        r = self.residuals(z)
        order = np.argsort(-r)
        return [(self.names[i], float(r[i])) for i in order if r[i] > tolerance]

    def variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.config
        # |alpha4| T stays below ~4: exp(alpha4 t) varies at most ~50-fold over a step.
        per_output_lo = np.array([-3.0, 0.5, -3.0, -5.0, -3.0])
        per_output_hi = np.array([3.0, 25.0, 3.0, 5.0, 3.0])
        lo = np.concatenate(
            [
                np.tile(per_output_lo, NUM_OUTPUTS),
                [cfg.v_hip_bounds[0], cfg.step_time_bounds[0], -0.6],
            ]
        )
        hi = np.concatenate(
            [
                np.tile(per_output_hi, NUM_OUTPUTS),
                [cfg.v_hip_bounds[1], cfg.step_time_bounds[1], 0.0],
            ]
        )
        return lo, hi


@dataclasses.dataclass
class OptimizationResult:
    design: GaitDesign
    success: bool
    solver: str
    status: str
    cost: float
    max_residual: float
    phzd_residual: float
    violated: list[tuple[str, float]]  # rows above the feasibility tolerance, worst first


def optimize(
    problem: PhzdProblem,
    initial: GaitDesign | None = None,
    print_file: str = "",
    feasibility_only: bool = False,
) -> OptimizationResult:
    """Solves the PHZD gait optimization from `initial` (default: the human fit) with
    config.solver; with `feasibility_only`, without the cost (a feasible point near `initial`)
    and with config.feasibility_solver. SNOPT scales its feasibility tolerance with the
    variables: a cost-free solve asks for a tenth of ours."""
    cfg = problem.config
    z0 = (initial or problem.initial_guess()).pack()
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(NUM_VARIABLES, "z")
    lo, hi = problem.variable_bounds()
    prog.AddBoundingBoxConstraint(lo, hi, z)
    if not feasibility_only:
        prog.AddCost(with_gradients(problem.cost), z)
    prog.AddConstraint(
        with_gradients(problem.constraint_values),
        problem.lower,
        problem.upper,
        z,
        description="phzd_gait",
    )
    options = SolverOptions()
    solver_feasibility = cfg.feasibility_tolerance * (0.1 if feasibility_only else 1.0)
    solver_name = cfg.feasibility_solver if feasibility_only else cfg.solver
    if solver_name == "snopt":
        solver = SnoptSolver()
        sid = solver.solver_id()
        options.SetOption(sid, "Major iterations limit", cfg.major_iterations)
        options.SetOption(sid, "Iterations limit", 100000)
        options.SetOption(sid, "Major optimality tolerance", cfg.optimality_tolerance)
        options.SetOption(sid, "Major feasibility tolerance", solver_feasibility)
        if print_file:
            options.SetOption(sid, "Print file", print_file)
            options.SetOption(sid, "Major print level", 1)
    else:
        solver = IpoptSolver()
        sid = solver.solver_id()
        options.SetOption(sid, "max_iter", cfg.major_iterations)
        options.SetOption(sid, "tol", cfg.optimality_tolerance)
        options.SetOption(sid, "constr_viol_tol", solver_feasibility)
        options.SetOption(sid, "print_level", 0)
    result = solver.Solve(prog, np.clip(z0, lo, hi), options)
    z_opt = result.GetSolution(z)
    if solver_name == "snopt":
        status = f"SNOPT info {result.get_solver_details().info}"
    else:
        status = f"IPOPT status {result.get_solver_details().status}"
    violated = problem.violated(z_opt, cfg.feasibility_tolerance)
    return OptimizationResult(
        design=GaitDesign.unpack(z_opt),
        success=bool(result.is_success()) and not violated,
        solver=solver_name,
        status=status,
        cost=float(problem.cost(z_opt)),
        max_residual=float(np.max(problem.residuals(z_opt))),
        phzd_residual=problem.phzd_residual(z_opt),
        violated=violated,
    )


def optimize_staged(
    problem: PhzdProblem, log=None, start: GaitDesign | None = None
) -> list[OptimizationResult]:
    """The cold-start recipe: from `start` (default: the human fit, problem.initial_guess),
    config.feasibility_solver first finds a
    feasible point without the cost (stage "feasibility", with the first hip-velocity bound),
    then config.solver solves the full problem once per entry of
    config.min_hip_velocity_ratio, each warm-started from the previous stage; stops at the
    first stage that fails. A stage that ends within 1e-4 of feasibility is polished by a
    cost-free solve from its end point, which moves it by about its residual."""
    results, initial = [], start
    ratios = problem.config.min_hip_velocity_ratio
    stages = [("feasibility", ratios[0])] + [("optimal", r) for r in ratios]
    for kind, ratio in stages:
        problem.min_hip_velocity_ratio = ratio
        result = optimize(problem, initial, feasibility_only=kind == "feasibility")
        if not result.success and result.max_residual < 1e-4:
            polished = optimize(problem, result.design, feasibility_only=True)
            polished.status = f"{result.status}, polished: {polished.status}"
            result = polished
        results.append(result)
        if log:
            d = result.design
            log(
                f"stage {kind}, hip velocity ratio >= {ratio}: {result.status}, cost "
                f"{result.cost:.4g}, largest residual {result.max_residual:.2g}, v_hip "
                f"{d.v_hip:.3f} m/s, T {d.step_time:.3f} s"
            )
        if not result.success:
            break
        initial = result.design
    return results


def gait_from_result(problem: PhzdProblem, result: OptimizationResult, human_fit: str) -> Gait:
    impact = problem.impact(result.design)
    d = result.design
    return Gait(
        model=problem.model,
        model_fingerprint=problem.geometry.fingerprint(),
        stance=problem.stance,
        output_names=list(OUTPUT_NAMES),
        alpha=[[float(x) for x in row] for row in d.alpha],
        v_hip=d.v_hip,
        p_hip_plus=d.p_hip_plus,
        step_time=d.step_time,
        step_length=impact.step_length,
        hip_velocity_ratio=impact.hip_velocity_ratio,
        solver=result.solver,
        solver_status=result.status,
        cost=result.cost,
        max_constraint_residual=result.max_residual,
        phzd_residual=result.phzd_residual,
        human_fit=human_fit,
        design=problem.config,
    )


def design_of(gait: Gait) -> GaitDesign:
    p = gait.params
    return GaitDesign(
        alpha=p.alpha, v_hip=p.v_hip, step_time=gait.step_time, p_hip_plus=p.p_hip_plus
    )
