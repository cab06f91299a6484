"""The centroidal angular momentum in the plane and its CLF term (eqs. 53-56, 59-61).

k = A_k v is the angular momentum about the COM along +y (the plane's axis; eq. 54's K x), with
k_dot = A_k v_dot + bias_k. Summed over the bodies (mass m, COM p, rotational inertia I_W about
it in world, Jacobians of the COM's translational velocity J_v and of the angular velocity J_w,
bias accelerations b_v, b_w):

    A_k    = sum e_y' (I_W J_w + m [p - p_com]x J_v)
    bias_k = sum e_y' (I_W b_w + w x I_W w + m [p - p_com]x b_v)

(the sum of (v_i - v_com) x m v_i vanishes). `AngularMomentumClf` is the second Lyapunov
condition of the CLF-K-QP with its own slack delta_k: V_k = (k - R)^2 (eq. 55),

    L_f V_k + L_g V_k u <= -(gamma_k / epsilon_k) V_k + delta_k                (eqs. 56, 59)

with k_dot = A_k (V_u u + V_0) + bias_k - R_dot under the contact model of eq. 34, and
p_2 delta_k^2 in the cost (eq. 57). Its target (R, R_dot) comes in ClfProblem.targets.
"""

import numpy as np
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable

from drake_biped.control.clf_qp import ClfProblem, ClfRow, ClfTerm, ContactDynamics
from drake_biped.control.robot_model import RobotModel, RobotSnapshot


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


class AngularMomentumClf(ClfTerm):
    """The CLF-K term (eqs. 55-61): V_k = (k - R)^2 decays at gamma_k / epsilon_k, relaxed by
    its own slack delta_k (weight p_2, eq. 57).

    Args:
        momentum: the robot's CentroidalMomentum.
        rate: gamma_k / epsilon_k [1/s].
        relaxation_weight: p_2 on delta_k^2 [1/(V_k/s)^2].
    """

    slack = "delta_k"

    def __init__(self, momentum: CentroidalMomentum, rate: float, relaxation_weight: float):
        if not rate > 0 or not relaxation_weight > 0:
            raise ValueError("AngularMomentumClf: rate and relaxation_weight must be positive")
        self.momentum, self.rate, self.weight = momentum, rate, relaxation_weight

    def row(self, snap: RobotSnapshot, dyn: ContactDynamics, problem: ClfProblem) -> ClfRow:
        R, R_dot = problem.targets[self.slack]
        k, A_k, bias = self.momentum.evaluate(np.concatenate([snap.q, snap.v]))
        e = k - R
        V = e * e
        # V_k_dot = 2 e (A_k (V_u u + V_0) + bias - R_dot) <= -rate V + delta_k
        return ClfRow(
            V=V,
            a=2.0 * e * (A_k @ dyn.V_u),
            ub=-self.rate * V - 2.0 * e * (A_k @ dyn.V_0 + bias - R_dot),
            slack_hessian=2.0 * self.weight,
            slack_linear=0.0,
        )
