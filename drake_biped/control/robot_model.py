"""The controller's view of the robot: dynamics and kinematics of one state, in the plane.

`RobotModel.evaluate(x)` fills a `RobotSnapshot` from the controller's own plant and context:
the terms of eq. (1) (D = M, H = bias, B) and the planar kinematics every output and contact
constraint needs. Planar quantities keep Drake's world components: translations (x, z) and the
angular component about +y (`wy`); planar angles (pitch) turn about -y like every joint of the
model, so a pitch rate is -wy.

The COM's terms come from the mass matrix and the Coriolis term, with no plant call of their
own: the planar base's x and z lead v and translate every body along world x and z, so M's
base-translation rows are the linear momentum's, M_xz v = m v_com (J_com = M_xz / m); the
kinetic energy does not depend on the base's position, so Lagrange's equations give
d/dt (M_xz v) = M_xz v_dot + (C v)_xz (Jdot_com v = (C v)_xz / m); and the gravity forces are
tau_g = m J_com' g = M_xz' g. (Checked against Drake's own at construction.)

With `compiled` (default COMPILED_DYNAMICS), M, H, the COM and the soles' terms come from one
compiled call (planar_dynamics.py: the composite rigid body and recursive Newton-Euler
algorithms in the plane) on the parameters of the model's context, checked against Drake's
own calls at construction and after `parameters_changed` (a model error). A model the kernel
does not support, or one where it disagrees with Drake, keeps Drake's calls with a warning
(not an error: a scenario may name any model file with AMBER 3's joints; it runs, slower).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from drake_biped.control.planar_dynamics import PlanarTree, UnsupportedModel
from drake_biped.model_params import LEGS
from drake_biped.plant import SOLE_FRAMES, effort_limits, make_control_plant, robot_indices

# Rows of Drake's 6-row spatial Jacobians / accelerations that the plane keeps: (vx, vz, wy).
PLANAR_ROWS = np.array([3, 5, 1])
# Whether RobotModel evaluates with the compiled kernel (planar_dynamics.py) by default. Its
# terms agree with Drake's to the last bits (tests/test_planar_dynamics.py: 2e-15 relative),
# about 75 us less per tick. The QP data then differ from a recording made with Drake's calls by
# rounding that small differences amplify (the CLF-K bound, 2 (k - R)(...) with k - R a small
# difference of momenta: 1.5e-12): tests/test_tick_reference.py checks the assembly with
# Drake's calls at 1e-12 and the kernel's QP data against Drake's path separately.
COMPILED_DYNAMICS = True
# What PlanarTree.evaluate returns, in order.
KERNEL_TERMS = (
    "M",
    "H",
    "COM",
    "J_com",
    "Jdot_com v",
    "sole Jacobians",
    "sole Jdot v",
    "sole poses",
)


@dataclasses.dataclass
class SoleKinematics:
    """A sole frame's pose, Jacobian and bias acceleration in the plane."""

    pose: np.ndarray  # (x [m], z [m], pitch [rad] about -y)
    J: np.ndarray  # (3, nv): rows vx, vz, wy of the sole frame origin
    Jdot_v: np.ndarray  # (3,): bias acceleration (vx, vz, wy)


@dataclasses.dataclass
class RobotSnapshot:
    """Everything a controller tick needs about one state x = (q, v)."""

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray  # (nv, nv) mass matrix D(q) of eq. (1)
    bias: np.ndarray  # (nv,) H(q, v) of eq. (1): Coriolis minus gravity generalized forces
    com: np.ndarray  # (x, z) [m]
    J_com: np.ndarray  # (2, nv)
    com_Jdot_v: np.ndarray  # (2,)
    torso_pitch: float  # [rad] about -y
    torso_pitch_rate: float  # [rad/s]
    soles: dict[str, SoleKinematics]
    J_soles: np.ndarray  # (6, nv): the soles' J rows, left then right (soles[...].J are views)
    Jdot_v_soles: np.ndarray  # (6,)

    def contact_rows(self, stance: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """(J, Jdot_v) of the supporting soles, stacked in `stance` order."""
        if stance == LEGS:
            return self.J_soles, self.Jdot_v_soles
        if len(stance) == 1:  # one sole's rows: views, no copies
            sole = self.soles[stance[0]]
            return sole.J, sole.Jdot_v
        J = np.vstack([self.soles[leg].J for leg in stance])
        return J, np.concatenate([self.soles[leg].Jdot_v for leg in stance])


class RobotModel:
    """Evaluates `RobotSnapshot`s with a private plant and context built from `model` (the
    context holds the parameters; the compiled path does not write its state).

    Args:
        model: the model file (package URL or path) the simulation uses.
        compiled: evaluate with the compiled kernel (None: COMPILED_DYNAMICS); a model the
            kernel does not support keeps Drake's calls either way.
    """

    def __init__(self, model: str, compiled: bool | None = None):
        self.compiled = COMPILED_DYNAMICS if compiled is None else compiled
        self.plant: MultibodyPlant = make_control_plant(model)
        self.context = self.plant.CreateDefaultContext()
        self.indices = robot_indices(self.plant)
        self.B = self.plant.MakeActuationMatrix()
        self._world = self.plant.world_frame()
        self._soles = {leg: self.plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS}
        self._torso_pitch_q = self.indices.base_pitch
        self._torso_pitch_v = self.plant.GetJointByName("base").velocity_start() + 2
        self._origin = np.zeros(3)
        self._torso_pitch_row = np.zeros(self.indices.nv)
        self._torso_pitch_row[self._torso_pitch_v] = 1.0
        self._leg_q = {leg: self.indices.joint_q[3 * k : 3 * k + 3] for k, leg in enumerate(LEGS)}
        self._sole_rows = [(leg, slice(3 * k, 3 * k + 3)) for k, leg in enumerate(LEGS)]
        ix = self.indices
        if (ix.base_x, ix.base_z) != (0, 1) or ix.nq != ix.nv:
            raise ValueError("RobotModel: the planar base's x and z must lead q and v")
        self._gravity_xz = self.plant.gravity_field().gravity_vector()[::2].copy()
        self.parameters_changed()

    def parameters_changed(self) -> None:
        """Re-reads the model's parameters from `context` (call after changing them, as
        fault_injection's model error does): the total mass and the compiled kernel's
        parameters, each checked against Drake's calls."""
        self._inverse_mass = 1.0 / self.plant.CalcTotalMass(self.context)
        self.kernel: PlanarTree | None = None
        if not self.compiled:
            self._check_com_terms()
            return
        try:
            kernel = PlanarTree(self.plant, self.context, list(self._soles.values()))
            self._check_kernel(kernel)
        except UnsupportedModel as error:
            warnings.warn(
                f"RobotModel: {error}; evaluating with Drake's calls (slower)", stacklevel=2
            )
            self._check_com_terms()  # Drake's path's COM terms, as with compiled=False
        else:
            self.kernel = kernel
            self._buffer = np.empty(kernel.size)  # evaluate(reuse=True)'s
            self._reused = self._snapshot(self._buffer)
        self._check_com_terms()

    @property
    def nv(self) -> int:
        return self.indices.nv

    def torque_limits(self, limit: float | None = None) -> np.ndarray:
        """|u| bounds per actuator [N m]: `limit` for all, or (None) the model's effort limits."""
        if limit is not None:
            return np.full(self.indices.nu, float(limit))
        return effort_limits(self.plant)

    def evaluate(self, state: np.ndarray, reuse: bool = False) -> RobotSnapshot:
        """The snapshot of x = (q, v) (the context's state is not touched on the kernel path).

        With `reuse` (a controller's tick, whose snapshot lives for the tick) the compiled path
        returns the model's own snapshot, its arrays (q and v copies of the state's) overwritten
        in place by the next evaluate(reuse=True): one compiled call, no arrays or objects made
        (20 us less per tick, closed loop). Without it every snapshot is new."""
        if self.kernel is None:
            return self._evaluate_plant(state)
        nx = self.indices.nq + self.indices.nv
        if state.shape != (nx,):  # the kernel indexes without bounds checks
            raise ValueError(f"RobotModel.evaluate: a state of shape {state.shape}, not ({nx},)")
        if reuse:
            snap, buffer = self._reused, self._buffer
        else:
            buffer = np.empty(self.kernel.size)
            snap = self._snapshot(buffer)
        self.kernel.fill(state, buffer)
        snap.torso_pitch = state.item(self._torso_pitch_q)  # Python floats, no numpy scalars
        snap.torso_pitch_rate = state.item(self.indices.nq + self._torso_pitch_v)
        return snap

    def _snapshot(self, buffer: np.ndarray) -> RobotSnapshot:
        """A snapshot whose arrays view `buffer` (PlanarTree.views' layout), for `fill`."""
        q, v, M, bias, com, J_com, com_Jdot_v, J_soles, Jdv_soles, poses = self.kernel.views(buffer)
        soles = {
            leg: SoleKinematics(poses[k], J_soles[rows], Jdv_soles[rows])
            for k, (leg, rows) in enumerate(self._sole_rows)
        }
        # (the torso's pitch and rate: set by `evaluate`)
        return RobotSnapshot(
            q, v, M, bias, com, J_com, com_Jdot_v, 0.0, 0.0, soles, J_soles, Jdv_soles
        )

    def _evaluate_plant(self, state: np.ndarray) -> RobotSnapshot:
        """`evaluate` with Drake's calls on the context (the kernel's reference)."""
        plant, ctx, world, kV = self.plant, self.context, self._world, JacobianWrtVariable.kV
        nq = self.indices.nq
        q, v = state[:nq], state[nq:]
        plant.SetPositionsAndVelocities(ctx, state)
        M = plant.CalcMassMatrix(ctx)
        Cv = plant.CalcBiasTerm(ctx)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        M_xz = M[:2]  # m J_com, the COM's terms from M and C v (module docstring)
        bias = Cv - self._gravity_xz @ M_xz  # H = C v - tau_g
        soles = {}
        # Both soles' rows in one array ([left; right]), so double support needs no stacking.
        J_soles = np.empty((3 * len(LEGS), self.indices.nv))
        Jdv_soles = np.empty(3 * len(LEGS))
        for k, (leg, frame) in enumerate(self._soles.items()):
            rows = slice(3 * k, 3 * k + 3)
            J = plant.CalcJacobianSpatialVelocity(ctx, kV, frame, self._origin, world, world)
            Ab = plant.CalcBiasSpatialAcceleration(ctx, kV, frame, self._origin, world, world)
            p = plant.CalcPointsPositions(ctx, frame, self._origin, world)
            J.take(PLANAR_ROWS, axis=0, out=J_soles[rows], mode="clip")
            Ab.get_coeffs().take(PLANAR_ROWS, out=Jdv_soles[rows], mode="clip")
            # Every joint turns about -y: a sole's pitch is the sum of the angles above it.
            hip, knee, ankle = self._leg_q[leg]
            pitch = q[self._torso_pitch_q] + q[hip] + q[knee] + q[ankle]
            soles[leg] = SoleKinematics(
                pose=np.array([p[0, 0], p[2, 0], pitch]), J=J_soles[rows], Jdot_v=Jdv_soles[rows]
            )
        return RobotSnapshot(
            q=q,
            v=v,
            M=M,
            bias=bias,
            com=com[::2],
            J_com=M_xz * self._inverse_mass,
            com_Jdot_v=Cv[:2] * self._inverse_mass,
            torso_pitch=float(q[self._torso_pitch_q]),
            torso_pitch_rate=float(v[self._torso_pitch_v]),
            soles=soles,
            J_soles=J_soles,
            Jdot_v_soles=Jdv_soles,
        )

    def _check_kernel(self, kernel: PlanarTree) -> None:
        """The kernel's terms against Drake's (`_evaluate_plant`) at states that move every
        joint; UnsupportedModel if they differ beyond rounding."""
        default = self.plant.GetPositionsAndVelocities(self.context)
        nq, nv = self.indices.nq, self.nv
        rng = np.random.default_rng(0)
        states = [np.concatenate([np.linspace(0.1, 0.4, nq), np.linspace(-1.0, 1.0, nv)])]
        states += [np.concatenate([rng.uniform(-1, 1, nq), rng.normal(0, 2, nv)]) for _ in range(3)]
        for state in states:
            ours = kernel.evaluate(state)
            snap = self._evaluate_plant(state)
            plant, ctx, world, kV = self.plant, self.context, self._world, JacobianWrtVariable.kV
            drakes = (
                snap.M,
                plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx),
                snap.com,
                plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, world, world)[::2],
                plant.CalcBiasCenterOfMassTranslationalAcceleration(ctx, kV, world, world)[::2],
                snap.J_soles,
                snap.Jdot_v_soles,
                np.array([snap.soles[leg].pose for leg in LEGS]),
            )
            for name, a, b in zip(KERNEL_TERMS, ours, drakes, strict=True):
                if not np.abs(a - b).max() <= 1e-9 * max(1.0, np.abs(b).max()):
                    raise UnsupportedModel(f"the compiled {name} differs from Drake's")
        self.plant.SetPositionsAndVelocities(self.context, default)

    def _check_com_terms(self) -> None:
        """The COM's terms of `evaluate` against Drake's, at a state that moves every joint."""
        plant, ctx, world, kV = self.plant, self.context, self._world, JacobianWrtVariable.kV
        nq = self.indices.nq
        default = plant.GetPositionsAndVelocities(ctx)
        state = np.concatenate([np.linspace(0.1, 0.4, nq), np.linspace(-1.0, 1.0, self.nv)])
        snap = self.evaluate(state)
        plant.SetPositionsAndVelocities(ctx, state)  # the kernel path leaves the context alone
        J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, world, world)
        com_bias = plant.CalcBiasCenterOfMassTranslationalAcceleration(ctx, kV, world, world)
        bias = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
        for name, ours, drakes in (
            ("J_com", snap.J_com, J_com[::2]),
            ("com_Jdot_v", snap.com_Jdot_v, com_bias[::2]),
            ("bias", snap.bias, bias),
        ):
            if not np.allclose(ours, drakes, rtol=1e-9, atol=1e-9):
                raise ValueError(f"RobotModel: {name} from M and C v differs from Drake's")
        plant.SetPositionsAndVelocities(ctx, default)

    def torso_pitch_jacobian(self) -> np.ndarray:
        """The (constant) Jacobian row of the torso's pitch; do not modify."""
        return self._torso_pitch_row
