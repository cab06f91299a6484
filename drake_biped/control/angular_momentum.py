"""The centroidal momentum in the plane (eqs. 38-46, 53-54) and its CLF term (eqs. 55-61).

`CentroidalMomentumMatrix` is the one the controller uses, from the tick's RobotSnapshot alone.
Eqs. (38-46) sum each body's momentum and shift it to the COM: h^G = A^G v. For this floating
base (PlanarJoint: x, z and a pitch about -y at the torso's origin o) that sum is already in
the mass matrix: the generalized momenta of the base coordinates, M_b v (rows x, z, pitch of M),
are the linear momentum L = (L_x, L_z) and the angular momentum about o along -y (a
translation of the base moves every body alike, a base rotation turns all of them about o).
Shifted to the COM, r = p_com - o, along +y:

    A_l = M_x,z                     (linear rows of A^G)
    A_k = -M_pitch - (r_z M_x - r_x M_z)                                    (eqs. 46, 53-54)

With C v = H + tau_g (the snapshot's H plus gravity, tau_g = m J_com' g), Lagrange's equations
give d/dt (M_b v) = M_b v_dot + (C v)_b + dT/dq_b. The kinetic energy T does not depend on the
base's x and z; it does depend on its pitch, since v's base translation stays in world axes
while the robot turns: dT/dpitch = -a' (o_dot x L) (a = -e_y, the pitch axis), the -o_dot x L
that the angular momentum about a moving point o gains. Shifting to the COM adds
-(r_dot x L) = o_dot x L (v_com is parallel to L), which cancels it, so the bias terms
A-dot^G v are

    bias_l = (C v)_x,z
    bias_k = -(C v)_pitch - (r_z (C v)_x - r_x (C v)_z)

`CentroidalMomentum` is the per-body sum of eqs. (38-45) with Drake's Jacobians, slow (the
tests' reference). Summed over the bodies (mass m, COM p, rotational inertia I_W about it in
world, Jacobians of the COM's translational velocity J_v and of the angular velocity J_w, bias
accelerations b_v, b_w):

    A_k    = sum e_y' (I_W J_w + m [p - p_com]x J_v)
    bias_k = sum e_y' (I_W b_w + w x I_W w + m [p - p_com]x b_v)

(the sum of (v_i - v_com) x m v_i vanishes). `AngularMomentumClf` is the second Lyapunov
condition of the CLF-K-QP with its own slack delta_k (the chapter's delta_2): V_k = (k - R)^2
(eq. 55),

    L_f V_k + L_g V_k u <= -(gamma_k / epsilon_k) V_k + delta_k                (eqs. 56, 59)

with k_dot = A_k (V_u u + V_0) + bias_k - R_dot under the contact model of eq. 34, and
p_2 delta_k^2 in the cost (eq. 57). Its target (R, R_dot) comes in ClfProblem.targets.
"""

import dataclasses

import numpy as np
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable

from drake_biped.control.clf_qp import ClfProblem, ClfRow, ClfTerm, ContactDynamics
from drake_biped.control.robot_model import RobotModel, RobotSnapshot
from drake_biped.human_inspired import compiled as human_compiled


@dataclasses.dataclass
class Momentum:
    """The centroidal momentum of one state (eqs. 46, 53-54), planar: h^G = (L_x, L_z, k)."""

    k: float  # angular momentum about the COM along +y [N m s]
    A_k: np.ndarray  # (nv,) its row of A^G
    bias_k: float  # A-dot_k v [N m]: k_dot = A_k v_dot + bias_k
    L: np.ndarray  # (2,) linear momentum (x, z) [N s]
    A_l: np.ndarray  # (2, nv) the linear rows of A^G (a view of M: do not modify)
    bias_l: np.ndarray  # (2,) A-dot_l v [N]


class CentroidalMomentumMatrix:
    """A^G, h^G and A-dot^G v from a RobotSnapshot's M, H and COM (module docstring; one
    compiled call, no plant call).

    Args:
        robot: the controller's RobotModel (its base indices, total mass and gravity).
    """

    def __init__(self, robot: RobotModel):
        plant, ix = robot.plant, robot.indices
        if not (ix.base_x, ix.base_z, ix.base_pitch) == (0, 1, 2) or ix.nq != ix.nv:
            raise ValueError("CentroidalMomentumMatrix: the planar base must lead q and v")
        self._x, self._z, self._pitch = ix.base_x, ix.base_z, ix.base_pitch
        mass = plant.CalcTotalMass(robot.context)
        g = plant.gravity_field().gravity_vector()
        self.mg = mass * g[::2]  # (x, z) of the weight [N]
        human_compiled.load()

    def evaluate(self, snap: RobotSnapshot, out: Momentum | None = None) -> Momentum:
        """h^G of `snap` (one compiled call, human_inspired/compiled.centroidal_momentum: C v
        of the base rows from H = C v - tau_g, tau_g = J_com' m g), into `out`'s arrays when
        given (the tick's, reused), else a new Momentum."""
        if out is None:
            nv = snap.v.shape[0]
            out = Momentum(0.0, np.empty(nv), 0.0, np.empty(2), snap.M[:2], np.empty(2))
        else:
            out.A_l = snap.M[:2]
        out.k, out.bias_k = human_compiled.centroidal_momentum(
            snap.M, snap.bias, snap.J_com, snap.com[0], snap.com[1], snap.q, snap.v, self.mg,
            out.A_k, out.L, out.bias_l,
        )  # fmt: skip
        return out


class CentroidalMomentum:
    """k, A_k and bias_k of a robot's states (its own plant and context).

    Args:
        robot: the controller's RobotModel.
    """

    def __init__(self, robot: RobotModel):
        self.robot = robot
        plant = robot.plant
        self._bodies = []
        for index in range(plant.num_bodies()):
            body = plant.get_body(BodyIndex(index))
            inertia = body.default_spatial_inertia()
            if inertia.get_mass() > 0:
                com = inertia.get_com()
                I_com = inertia.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
                self._bodies.append((body.body_frame(), inertia.get_mass(), com, I_com))

    def evaluate(self, state: np.ndarray) -> tuple[float, np.ndarray, float]:
        """(k, A_k, bias_k) at `state` [kg m^2/s, kg m^2/s per unit v, kg m^2/s^2]."""
        robot = self.robot
        plant, ctx = robot.plant, robot.context
        world = plant.world_frame()
        plant.SetPositionsAndVelocities(ctx, state)
        v = state[robot.indices.nq :]
        p_com = plant.CalcCenterOfMassPositionInWorld(ctx)
        kV = JacobianWrtVariable.kV
        A = np.zeros(robot.nv)
        bias = 0.0
        for frame, m, com, I_com in self._bodies:
            J = plant.CalcJacobianSpatialVelocity(ctx, kV, frame, com, world, world)
            b = plant.CalcBiasSpatialAcceleration(ctx, kV, frame, com, world, world).get_coeffs()
            p = plant.CalcPointsPositions(ctx, frame, com, world)[:, 0]
            R = frame.CalcRotationMatrixInWorld(ctx).matrix()
            I_W = R @ I_com @ R.T
            r = p - p_com
            w = J[:3] @ v
            # e_y' (r x f) = r_z f_x - r_x f_z
            A += I_W[1] @ J[:3] + m * (r[2] * J[3] - r[0] * J[5])
            bias += I_W[1] @ b[:3] + np.cross(w, I_W @ w)[1] + m * (r[2] * b[3] - r[0] * b[5])
        return float(A @ v), A, float(bias)


@dataclasses.dataclass
class AngularMomentumRegulation:
    """The CLF-K's gains (eqs. 55-57, 59-61), a scenario section (task.angular_momentum).

    V_k = (k - R)^2 must decay as V_k_dot <= -(gamma / epsilon) V_k + delta_2 (eq. 56 relaxed as
    eq. 59): gamma_k is a constant, epsilon_k the designer's knob; a smaller epsilon_k asks for
    faster convergence of the momentum to R (and may make the QP relax more). delta_2 costs
    p_2 delta_2^2 (eq. 57, `relaxation_weight`); p_1 on the CWF outputs' delta_1 is
    controller.qp.relaxation_weight.
    """

    gamma: float = 1.0  # gamma_k of eq. 56
    epsilon: float = 0.1  # epsilon_k of eq. 56 [s]: V_k's rate is gamma / epsilon [1/s]
    relaxation_weight: float = 1.0  # p_2 on delta_2^2 [1/((N m s)^2/s)^2]

    def __post_init__(self):
        for name in ("gamma", "epsilon", "relaxation_weight"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")

    @property
    def rate(self) -> float:
        return self.gamma / self.epsilon


@dataclasses.dataclass
class MomentumTarget:
    """What the CLF-K term takes in ClfProblem.targets["delta_k"]: R and R_dot [N m s, N m],
    and the tick's momentum if the task has it already (else the term evaluates it)."""

    R: float
    R_dot: float
    momentum: Momentum | None = None


class AngularMomentumClf(ClfTerm):
    """The CLF-K term (eqs. 55-61): V_k = (k - R)^2 decays at gamma_k / epsilon_k, relaxed by
    its own slack delta_k (the chapter's delta_2, weight p_2, eq. 57). Its target is a
    MomentumTarget (or a pair (R, R_dot)) in ClfProblem.targets["delta_k"].

    Args:
        momentum: the robot's CentroidalMomentumMatrix.
        rate: gamma_k / epsilon_k [1/s].
        relaxation_weight: p_2 on delta_k^2 [1/(V_k/s)^2].
    """

    slack = "delta_k"

    def __init__(self, momentum: CentroidalMomentumMatrix, rate: float, relaxation_weight: float):
        if not rate > 0 or not relaxation_weight > 0:
            raise ValueError("AngularMomentumClf: rate and relaxation_weight must be positive")
        self.momentum, self.rate, self.weight = momentum, rate, relaxation_weight
        self._row: ClfRow | None = None  # the term's row, refilled by every `row` call

    def row(self, snap: RobotSnapshot, dyn: ContactDynamics, problem: ClfProblem) -> ClfRow:
        """The term's row at this tick: the term's own ClfRow, refilled by the next call (the
        QP copies it into its rows at once; a new row a tick cost the CLF-K's assemble about
        4 us in the closed loop, diagrams/studies/human_tick_ab.py)."""
        target = problem.targets[self.slack]
        if not isinstance(target, MomentumTarget):
            target = MomentumTarget(*target)
        h = target.momentum or self.momentum.evaluate(snap)
        # V_k_dot = 2 e (A_k (V_u u + V_0) + bias_k - R_dot) <= -rate V + delta_k, e = k - R
        V_dyn = dyn.V if dyn.V is not None else np.column_stack([dyn.V_u, dyn.V_0])
        row = self._row
        if row is None or row.a.shape[0] != V_dyn.shape[1] - 1:
            a = np.empty(V_dyn.shape[1] - 1)
            row = self._row = ClfRow(0.0, a, 0.0, slack_hessian=2.0 * self.weight, slack_linear=0.0)
        row.V, row.ub = human_compiled.momentum_row(
            h.A_k, V_dyn, h.k - target.R, h.bias_k, target.R_dot, self.rate, row.a
        )
        return row
