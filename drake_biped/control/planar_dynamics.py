"""The terms of eq. (1), D(q) q'' + H(q, q') = B u, of a planar tree, in one compiled call.

`PlanarTree` reads a MultibodyPlant's parameters from a context (each body's mass, COM in its
frame and rotational inertia about y at its COM; each joint's frames on parent and child and
its axis sign; the sole frames' poses in their bodies; gravity; the actuators' reflected
inertias) and `PlanarTree.evaluate(state)` computes from x = (q, v), with numba
(`cache=True`, compiled.py's cache):

- D = M(q) by the composite rigid body algorithm (Featherstone, "Rigid Body Dynamics
  Algorithms", ch. 6): M_ik = S_i' I^c_k S_k for joint i = k and each joint above it, I^c_k the
  inertia of the subtree below joint k. In the plane, with J_k joint k's point (the revolute's
  axis), s_k its axis sign (+-y), d_k a prismatic joint's direction and the subtree's mass m,
  first moment h = m (c - J_k) and inertia I about J_k: M_ik = s_i s_k (I + (J_k - J_i) . h)
  for two revolutes, s_k d_i . (y x h) for a prismatic i, m d_i . d_k for two prismatics;
- C(q, v) v and the gravity forces tau_g (H = C v - tau_g) by the recursive Newton-Euler
  algorithm (ch. 5) at q'' = 0: outward, each body's angular velocity and the bias
  acceleration of its points (in the plane the bias angular acceleration is 0 and
  a_P = a_J - w^2 (P - J), plus 2 w x d q' across a prismatic joint); inward, each subtree's
  rate of momentum (F = sum m a_c and its moment n about J_k, shifted to the parent's J);
  (C v)_k = s_k n_k or d_k . F_k; tau_g,k = s_k (h x m g)_y or m d_k . g;
- the COM (x, z); each sole frame origin's (x, z), its Jacobian rows (vx, vz, wy) and its bias
  acceleration Jdot v (the point's acceleration at q'' = 0).

Every lever arm is a difference of nearby points (a body's size), so the rounding is that of
Drake's own (tests/test_planar_dynamics.py: 1e-16 of M's largest entry, 2e-15 of H's); the base's
translation moves the reference point with it, so the distance walked does not enter. The
planar base (x, z, pitch) is three chained one-dof joints (two prismatic, one revolute) through
massless links, so the tree is a list of one-dof links in topological order.

Supported: a PlanarJoint from the world whose plane is the world's x-z plane, revolute joints
about +-y whose frames are rotations about y (translations along y are allowed and have no
effect in the plane), sole frames rotated about y. Anything else raises `UnsupportedModel` at
construction (RobotModel then keeps Drake's calls).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, JointIndex

from drake_biped.control.compiled import _NJIT

PRISMATIC, REVOLUTE = 0, 1
# Columns of a link's float parameters (`PlanarTree.links_f`).
(PHI_PF, T_PF_X, T_PF_Z, AXIS_X, AXIS_Z, PHI_C, T_C_X, T_C_Z, MASS, COM_X, COM_Z, I_YY) = range(12)
# Columns of a link's integer parameters (`PlanarTree.links_i`).
PARENT, KIND, Q_INDEX, V_INDEX = range(4)
_EXACT = 1e-12  # how far from a rotation about y a fixed frame may be


class UnsupportedModel(ValueError):
    """The plant is not a planar tree `PlanarTree` computes."""


def _angle_about_y(R: np.ndarray, what: str) -> float:
    """phi of R = R_y(phi); UnsupportedModel if R is not a rotation about y."""
    if np.abs(R[1] - (0.0, 1.0, 0.0)).max() > _EXACT or np.abs(R[:, 1] - (0, 1, 0)).max() > _EXACT:
        raise UnsupportedModel(f"{what} is not a rotation about y")
    return float(np.arctan2(R[0, 2], R[0, 0]))


def _inverse(phi: float, t: np.ndarray) -> tuple[float, np.ndarray]:
    """The planar transform (phi, t)^-1: (-phi, -R(-phi) t), R(phi) the x-z block of R_y(phi)."""
    c, s = np.cos(phi), np.sin(phi)
    return -phi, -np.array([c * t[0] - s * t[1], s * t[0] + c * t[1]])


class PlanarTree:
    """The planar tree of `plant` with `context`'s parameters.

    Args:
        plant: a finalized plant: a planar base and revolute joints about +-y.
        context: a context of `plant` whose parameters to read (a model error lives there).
        sole_frames: the frames whose origins get rows (J, Jdot v, x-z position), in order.
    """

    def __init__(self, plant: MultibodyPlant, context, sole_frames: list):
        nv = plant.num_velocities()
        if plant.num_positions() != nv:
            raise UnsupportedModel("q and v differ in size")
        links_f, links_i = [], []
        link_of_body = {plant.world_body().index(): -1}
        joints = [plant.get_joint(JointIndex(i)) for i in range(plant.num_joints())]
        pending = [j for j in joints if j.num_velocities() > 0]
        if len(pending) != len(joints):
            raise UnsupportedModel("a joint without a degree of freedom (weld)")
        while pending:  # topological order: a joint once its parent body has a link
            ready = [j for j in pending if j.parent_body().index() in link_of_body]
            if not ready:
                raise UnsupportedModel("not a tree rooted at the world")
            for joint in ready:
                pending.remove(joint)
                parent = link_of_body[joint.parent_body().index()]
                for row_f, row_i in self._joint_links(joint, parent, len(links_f), context):
                    links_f.append(row_f)
                    links_i.append(row_i)
                link_of_body[joint.child_body().index()] = len(links_f) - 1
        if len(links_f) != nv or sorted(r[V_INDEX] for r in links_i) != list(range(nv)):
            raise UnsupportedModel("the joints' velocities do not cover v once each")
        for i in range(1, plant.num_bodies()):
            body = plant.get_body(BodyIndex(i))
            if body.index() not in link_of_body:
                raise UnsupportedModel(f"body {body.name()} hangs on no joint")
            inertia = body.CalcSpatialInertiaInBodyFrame(context)
            mass, com = inertia.get_mass(), inertia.get_com()
            if mass == 0.0:
                continue
            central = inertia.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
            links_f[link_of_body[body.index()]][MASS : I_YY + 1] = [
                mass,
                com[0],
                com[2],
                central[1, 1],
            ]
        self.links_f = np.array(links_f, dtype=float)
        self.links_i = np.array(links_i, dtype=np.int64)
        self.sole_link = np.array([link_of_body[f.body().index()] for f in sole_frames])
        sole_xz = []
        for frame in sole_frames:
            X = frame.CalcPoseInBodyFrame(context)
            _angle_about_y(X.rotation().matrix(), f"frame {frame.name()}")
            sole_xz.append(X.translation()[::2])
        self.sole_xz = np.array(sole_xz, dtype=float).reshape(len(sole_frames), 2)
        self.gravity_xz = plant.gravity_field().gravity_vector()[::2].copy()
        self.reflected = np.zeros(nv)
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            self.reflected[actuator.joint().velocity_start()] += actuator.calc_reflected_inertia(
                context
            )
        self.total_mass = float(self.links_f[:, MASS].sum())

    @staticmethod
    def _joint_links(joint, parent: int, first: int, context):
        """The (float, int) parameter rows of `joint`'s one-dof links (module docstring)."""
        X_PF = joint.frame_on_parent().CalcPoseInBodyFrame(context)
        X_CM = joint.frame_on_child().CalcPoseInBodyFrame(context)
        R_CM, p_CM = X_CM.rotation().matrix(), X_CM.translation()
        name, kind = joint.name(), joint.type_name()
        q0, v0 = joint.position_start(), joint.velocity_start()
        if kind == "revolute":
            axis = joint.revolute_axis()
            if np.abs(np.abs(axis) - (0.0, 1.0, 0.0)).max() > _EXACT:
                raise UnsupportedModel(f"joint {name}'s axis {axis} is not +-y")
            phi_PF = _angle_about_y(X_PF.rotation().matrix(), f"joint {name}'s parent frame")
            phi_c, t_c = _inverse(_angle_about_y(R_CM, f"joint {name}'s child frame"), p_CM[::2])
            t_PF = X_PF.translation()[::2]
            row = [phi_PF, t_PF[0], t_PF[1], float(np.sign(axis[1])), 0.0, phi_c, *t_c]
            return [(row + [0.0] * 4, [parent, REVOLUTE, q0, v0])]
        if kind == "planar" and parent == -1:
            # F's x and y span the world's x-z plane; the joint turns about F's z = s y_W.
            R_WF = X_PF.rotation().matrix()
            if abs(R_WF[1, 0]) > _EXACT or abs(R_WF[1, 1]) > _EXACT:
                raise UnsupportedModel(f"planar joint {name}'s plane is not the world's x-z")
            sign = float(np.sign(R_WF[1, 2]))
            # The child: R_WC = R_y(s theta) R_WF R_CM', p_C = o + R(s theta) (R_WF p_MC)_xz.
            phi_c = _angle_about_y(R_WF @ R_CM.T, f"planar joint {name}'s child frame")
            t_c = (R_WF @ (-R_CM.T @ p_CM))[::2]
            t_F = X_PF.translation()[::2]
            zero = [0.0] * 4
            return [
                ([0.0, t_F[0], t_F[1], R_WF[0, 0], R_WF[2, 0], 0.0, 0.0, 0.0] + zero, [
                    parent, PRISMATIC, q0, v0,
                ]),
                ([0.0, 0.0, 0.0, R_WF[0, 1], R_WF[2, 1], 0.0, 0.0, 0.0] + zero, [
                    first, PRISMATIC, q0 + 1, v0 + 1,
                ]),
                ([0.0, 0.0, 0.0, sign, 0.0, phi_c, t_c[0], t_c[1]] + zero, [
                    first + 1, REVOLUTE, q0 + 2, v0 + 2,
                ]),
            ]  # fmt: skip
        raise UnsupportedModel(f"joint {name} ({kind}) is not a revolute or a planar base")

    def evaluate(self, state: np.ndarray):
        """(M, C v, tau_g, com, J_soles, Jdot_v_soles, sole_xz) at state = (q, v)."""
        return planar_terms(
            state,
            self.links_i,
            self.links_f,
            self.sole_link,
            self.sole_xz,
            self.gravity_xz,
            self.reflected,
        )


@_NJIT
def planar_terms(state, links_i, links_f, sole_link, sole_xz, gravity, reflected):
    """M, C v, tau_g, the COM, the soles' J rows, Jdot v and (x, z) (module docstring)."""
    n = links_i.shape[0]
    nv = reflected.shape[0]
    # Per link: its frame's angle, origin, origin velocity and bias acceleration (q'' = 0); its
    # joint's point J (the revolute's axis, the prismatic's displaced origin) and its axis
    # (s, 0) or direction d; w its angular velocity. In the plane the bias angular
    # acceleration is 0 and w x (w x r) = -w^2 r.
    phi = np.empty(n)
    pos = np.empty((n, 2))
    vel = np.empty((n, 2))
    acc = np.empty((n, 2))
    w = np.empty(n)
    joint = np.empty((n, 2))
    axis = np.empty((n, 2))
    # The subtree below each link, about its J: mass, first moment h = m (c - J), inertia I_J;
    # the rate of its momentum at q'' = 0 (force F, moment n about J).
    m_c = np.empty(n)
    h_c = np.empty((n, 2))
    i_c = np.empty(n)
    force = np.empty((n, 2))
    moment = np.empty(n)
    translating = np.zeros(n, dtype=np.bool_)  # a prismatic link of the root's chain
    shift_x, shift_z = 0.0, 0.0
    for k in range(n):
        p = links_i[k, 0]
        f = links_f[k]
        qk, vk = state[links_i[k, 2]], state[nv + links_i[k, 3]]
        if p < 0:
            phi_p, px, pz, vx, vz, ax, az, w_p = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        else:
            phi_p, px, pz, vx, vz = phi[p], pos[p, 0], pos[p, 1], vel[p, 0], vel[p, 1]
            ax, az, w_p = acc[p, 0], acc[p, 1], w[p]
        # The joint's frame F on the parent: R(phi) t = (c tx + s tz, -s tx + c tz).
        c, s = np.cos(phi_p), np.sin(phi_p)
        phi_f = phi_p + f[0]
        rx, rz = c * f[1] + s * f[2], -s * f[1] + c * f[2]  # F's origin - the parent's
        if links_i[k, 1] == 0:  # prismatic along f[3:5] in F
            c, s = np.cos(phi_f), np.sin(phi_f)
            dx, dz = c * f[3] + s * f[4], -s * f[3] + c * f[4]
            phi_j, w_k = phi_f, w_p
            if p < 0 or translating[p]:  # the base: O moves with it (module docstring)
                translating[k] = True
                shift_x, shift_z = shift_x + dx * qk, shift_z + dz * qk
            else:
                rx, rz = rx + dx * qk, rz + dz * qk
            # a_J = a_p - w_p^2 r + 2 w_p x (d q'), v_J = v_p + w_p x r + d q'
            jvx, jvz = vx + w_p * rz + dx * vk, vz - w_p * rx + dz * vk
            jax = ax - w_p * w_p * rx + 2.0 * w_p * dz * vk
            jaz = az - w_p * w_p * rz - 2.0 * w_p * dx * vk
            axis[k, 0], axis[k, 1] = dx, dz
        else:  # revolute about f[3] y through F's origin
            phi_j, w_k = phi_f + f[3] * qk, w_p + f[3] * vk
            jvx, jvz = vx + w_p * rz, vz - w_p * rx
            jax, jaz = ax - w_p * w_p * rx, az - w_p * w_p * rz
            axis[k, 0], axis[k, 1] = f[3], 0.0
        jx, jz = px + rx, pz + rz
        joint[k, 0], joint[k, 1] = jx, jz
        # The link's frame: origin J + R(phi_j) t_c; a point's rates from J's.
        c, s = np.cos(phi_j), np.sin(phi_j)
        rx, rz = c * f[6] + s * f[7], -s * f[6] + c * f[7]
        phi[k], w[k] = phi_j + f[5], w_k
        pos[k, 0], pos[k, 1] = jx + rx, jz + rz
        vel[k, 0], vel[k, 1] = jvx + w_k * rz, jvz - w_k * rx
        acc[k, 0], acc[k, 1] = jax - w_k * w_k * rx, jaz - w_k * w_k * rz
        # The link's body: COM c = origin + R(phi) c_local; about J: h, I_J; m a_c and its
        # moment about J (I alpha = 0).
        mass = f[8]
        c, s = np.cos(phi[k]), np.sin(phi[k])
        ex, ez = rx + c * f[9] + s * f[10], rz - s * f[9] + c * f[10]  # c - J
        fx = mass * (jax - w_k * w_k * ex)
        fz = mass * (jaz - w_k * w_k * ez)
        m_c[k], h_c[k, 0], h_c[k, 1] = mass, mass * ex, mass * ez
        i_c[k] = f[11] + mass * (ex * ex + ez * ez)
        force[k, 0], force[k, 1] = fx, fz
        moment[k] = ez * fx - ex * fz
    M = np.zeros((nv, nv))
    Cv = np.empty(nv)
    tau_g = np.empty(nv)
    gx, gz = gravity[0], gravity[1]
    com = np.zeros(2)
    for k in range(n - 1, -1, -1):  # children first: link k's subtree is complete
        mass, hx, hz, inertia = m_c[k], h_c[k, 0], h_c[k, 1], i_c[k]
        jx, jz = joint[k, 0], joint[k, 1]
        k_v = links_i[k, 3]
        prismatic = links_i[k, 1] == 0
        # CRBA: M_ik = S_i' I^c_k S_k for i = k and up the path.
        if prismatic:
            dx, dz = axis[k, 0], axis[k, 1]
            M[k_v, k_v] = mass * (dx * dx + dz * dz) + reflected[k_v]
            Cv[k_v] = dx * force[k, 0] + dz * force[k, 1]
            tau_g[k_v] = mass * (dx * gx + dz * gz)
        else:
            sk = axis[k, 0]
            M[k_v, k_v] = inertia + reflected[k_v]
            Cv[k_v] = sk * moment[k]
            tau_g[k_v] = sk * (hz * gx - hx * gz)
        i = links_i[k, 0]
        while i >= 0:
            i_v = links_i[i, 3]
            ox, oz = jx - joint[i, 0], jz - joint[i, 1]  # J_k - J_i
            if prismatic:
                if links_i[i, 1] == 0:
                    value = mass * (axis[i, 0] * dx + axis[i, 1] * dz)
                else:  # (c - J_i) x m d
                    rx, rz = hx + mass * ox, hz + mass * oz
                    value = axis[i, 0] * (rz * dx - rx * dz)
            elif links_i[i, 1] == 0:  # d_i . (y x h)
                value = sk * (axis[i, 0] * hz - axis[i, 1] * hx)
            else:  # s_i s_k (I + (J_k - J_i) . h)
                value = axis[i, 0] * sk * (inertia + ox * hx + oz * hz)
            M[i_v, k_v] = value
            M[k_v, i_v] = value
            i = links_i[i, 0]
        # The subtree into its parent's: about the parent's J.
        p = links_i[k, 0]
        if p >= 0:
            ox, oz = jx - joint[p, 0], jz - joint[p, 1]
            m_c[p] += mass
            i_c[p] += inertia + 2.0 * (ox * hx + oz * hz) + mass * (ox * ox + oz * oz)
            h_c[p, 0] += hx + mass * ox
            h_c[p, 1] += hz + mass * oz
            moment[p] += moment[k] + oz * force[k, 0] - ox * force[k, 1]
            force[p, 0] += force[k, 0]
            force[p, 1] += force[k, 1]
        else:
            com[0] = jx + hx / mass + shift_x
            com[1] = jz + hz / mass + shift_z
    ns = sole_link.shape[0]
    J = np.zeros((3 * ns, nv))
    Jdv = np.zeros(3 * ns)
    points = np.empty((ns, 2))
    for i in range(ns):
        b = sole_link[i]
        c, s = np.cos(phi[b]), np.sin(phi[b])
        rx, rz = c * sole_xz[i, 0] + s * sole_xz[i, 1], -s * sole_xz[i, 0] + c * sole_xz[i, 1]
        px, pz = pos[b, 0] + rx, pos[b, 1] + rz
        points[i, 0], points[i, 1] = px + shift_x, pz + shift_z
        j = b
        while j >= 0:  # revolute: s (y x (P - J)) = s (dz, -dx); prismatic: d
            j_v = links_i[j, 3]
            if links_i[j, 1] == 0:
                J[3 * i, j_v], J[3 * i + 1, j_v] = axis[j, 0], axis[j, 1]
            else:
                sj = axis[j, 0]
                J[3 * i, j_v] = sj * (pz - joint[j, 1])
                J[3 * i + 1, j_v] = -sj * (px - joint[j, 0])
                J[3 * i + 2, j_v] = sj
            j = links_i[j, 0]
        w_b = w[b]
        Jdv[3 * i] = acc[b, 0] - w_b * w_b * rx
        Jdv[3 * i + 1] = acc[b, 1] - w_b * w_b * rz
    return M, Cv, tau_g, com, J, Jdv, points
