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
about +-y and prismatic joints along an axis in the x-z plane, whose frames are rotations about
y (translations along y are allowed and have no effect in the plane), sole frames rotated about
y. Anything else raises `UnsupportedModel` at
construction (RobotModel then keeps Drake's calls).
"""

from __future__ import annotations

import numba
import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, JointIndex

from drake_biped.control.compiled import array, kernel, warm_up

PRISMATIC, REVOLUTE = 0, 1
# Columns of a link's float parameters (`PlanarTree.links_f`): the joint frame F on the parent
# (angle, x, z), the axis (prismatic: its direction in F; revolute: its sign, 0), the link's
# frame in the joint's moved frame (angle, x, z), the body (mass, COM x, z in its frame, I_yy at
# the COM) and the actuator's reflected inertia on the link's velocity.
(PHI_PF, T_PF_X, T_PF_Z, AXIS_X, AXIS_Z, PHI_C, T_C_X, T_C_Z) = range(8)
(MASS, COM_X, COM_Z, I_YY, REFLECTED) = range(8, 13)
# Columns of a link's integer parameters (`PlanarTree.links_i`).
PARENT, KIND, Q_INDEX, V_INDEX = range(4)
# Columns of the kernel's per-link workspace (module docstring's quantities).
(W_PHI, W_X, W_Z, W_VX, W_VZ, W_AX, W_AZ, W_W, W_JX, W_JZ, W_DX, W_DZ) = range(12)
(W_M, W_HX, W_HZ, W_I, W_FX, W_FZ, W_N, W_TRANSLATING) = range(12, 20)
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
                    links_f.append(row_f + [0.0] * 5)  # the body and the actuator below
                    links_i.append(row_i)
                link_of_body[joint.child_body().index()] = len(links_f) - 1
        if sum(row[PARENT] == -1 for row in links_i) != 1:
            raise UnsupportedModel("more than one tree on the world")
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
        link_of_velocity = {row[V_INDEX]: k for k, row in enumerate(links_i)}
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            link = link_of_velocity[actuator.joint().velocity_start()]
            links_f[link][REFLECTED] += actuator.calc_reflected_inertia(context)
        self.links_f = np.array(links_f, dtype=float)
        self.links_i = np.array(links_i, dtype=np.int64)
        self.sole_link = np.array([link_of_body[f.body().index()] for f in sole_frames], np.int64)
        soles_f = []
        for frame in sole_frames:
            X = frame.CalcPoseInBodyFrame(context)
            phi = _angle_about_y(X.rotation().matrix(), f"frame {frame.name()}")
            soles_f.append([phi, *X.translation()[::2]])
        self.soles_f = np.array(soles_f, dtype=float).reshape(len(sole_frames), 3)
        self.gravity_xz = plant.gravity_field().gravity_vector()[::2].copy()
        # The kernel's scratch (one evaluate at a time per PlanarTree).
        self._work = np.empty((len(links_f), W_TRANSLATING + 1))
        self.size = buffer_size(nv, len(sole_frames))
        warm_up()  # planar_terms compiled (said so) or loaded here, not by its first call

    def views(self, buffer: np.ndarray) -> tuple[np.ndarray, ...]:
        """(q, v, M, H, COM, J_com, Jdot_com v, J_soles, Jdot_v_soles, sole poses): views of a
        buffer of `size` entries that `evaluate` fills (the layout of `buffer_size`)."""
        nv, ns = self.links_i.shape[0], self.sole_link.shape[0]
        sizes = (nv, nv, nv * nv, nv, 2, 2 * nv, 2, 3 * ns * nv, 3 * ns, 3 * ns)
        ends = np.cumsum(sizes).tolist()
        q, v, M, H, com, J_com, com_bias, J, Jdv, poses = (
            buffer[a:b] for a, b in zip([0, *ends[:-1]], ends, strict=True)
        )
        # M and J_com Fortran-ordered, as Drake's M and M[:2] (the numba kernels' signatures)
        M, J_com = M.reshape((nv, nv), order="F"), J_com.reshape((2, nv), order="F")
        return q, v, M, H, com, J_com, com_bias, J.reshape((3 * ns, nv)), Jdv, poses.reshape(ns, 3)

    def evaluate(self, state: np.ndarray, buffer: np.ndarray | None = None):
        """(M, H, COM, J_com, Jdot_com v, J_soles, Jdot_v_soles, sole poses) at state = (q, v):
        H = C v - tau_g; COM terms (x, z); the soles' J rows and Jdot v (vx, vz, wy), stacked
        in `sole_frames` order; their poses (x, z, pitch about -y), one row each. Views of
        `buffer` (`views`' layout; q and v first), a new one unless given."""
        buffer = np.empty(self.size) if buffer is None else buffer
        self.fill(state, buffer)
        return self.views(buffer)[2:]

    def fill(self, state: np.ndarray, buffer: np.ndarray) -> None:
        """`evaluate`'s terms into `buffer` (`views`' layout), one compiled call."""
        planar_terms(
            state, self.links_i, self.links_f, self.sole_link, self.soles_f, self.gravity_xz,
            self._work, buffer,
        )  # fmt: skip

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
        if kind == "prismatic":
            axis = joint.translation_axis()  # in F (and M), a unit vector
            if abs(axis[1]) > _EXACT:
                raise UnsupportedModel(f"joint {name}'s axis {axis} is not in the x-z plane")
            phi_PF = _angle_about_y(X_PF.rotation().matrix(), f"joint {name}'s parent frame")
            phi_c, t_c = _inverse(_angle_about_y(R_CM, f"joint {name}'s child frame"), p_CM[::2])
            t_PF = X_PF.translation()[::2]
            row = [phi_PF, t_PF[0], t_PF[1], axis[0], axis[2], phi_c, *t_c]
            return [(row + [0.0] * 4, [parent, PRISMATIC, q0, v0])]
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
        raise UnsupportedModel(
            f"joint {name} ({kind}) is not a revolute, a prismatic or a planar base"
        )


def buffer_size(nv: int, num_soles: int) -> int:
    """The entries of `planar_terms`' output buffer: q, v, M, H, COM, J_com, Jdot_com v, the
    soles' J, Jdot v and poses, flat, in this order."""
    return 2 * nv + nv * nv + nv + 4 + 2 * nv + 3 * num_soles * (nv + 2)


_C1, _C2 = array(1), array(2)
_I2, _I1 = array(2, dtype=numba.int64), array(1, dtype=numba.int64)


@kernel((_C1, _I2, _C2, _I1, _C2, _C1, _C2, _C1))
def planar_terms(state, links_i, links_f, sole_link, soles_f, gravity, work, out):
    """`PlanarTree.evaluate`'s terms (module docstring) into `out` (`PlanarTree.views`' layout:
    one buffer, not eight arrays to return); `work`: (links, 20) scratch."""
    n = links_i.shape[0]
    nv = state.shape[0] // 2
    ns = sole_link.shape[0]
    out[: 2 * nv] = state
    a = 2 * nv
    M_t = out[a : a + nv * nv].reshape((nv, nv))  # M's transpose in C order: M in Fortran's
    bias = out[a + nv * nv : a + nv * nv + nv]
    a += nv * nv + nv
    com, J_com_t = out[a : a + 2], out[a + 2 : a + 2 + 2 * nv].reshape((nv, 2))
    com_bias = out[a + 2 + 2 * nv : a + 4 + 2 * nv]
    a += 4 + 2 * nv
    J = out[a : a + 3 * ns * nv].reshape((3 * ns, nv))
    Jdv = out[a + 3 * ns * nv : a + 3 * ns * (nv + 1)]
    poses = out[a + 3 * ns * (nv + 1) : a + 3 * ns * (nv + 2)].reshape((ns, 3))
    # Outward: per link its frame's angle, origin, origin velocity and bias acceleration
    # (q'' = 0), its joint's point J and axis (s, 0) or direction d, its angular velocity w; and
    # its body's m, h = m (c - J), I about J, m a_c and its moment about J (I alpha = 0).
    shift_x, shift_z = 0.0, 0.0
    total = 0.0
    for k in range(n):
        p = links_i[k, PARENT]
        f = links_f[k]
        qk, vk = state[links_i[k, Q_INDEX]], state[nv + links_i[k, V_INDEX]]
        if p < 0:
            phi_p, px, pz, vx, vz, ax, az, w_p = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        else:
            phi_p, px, pz = work[p, W_PHI], work[p, W_X], work[p, W_Z]
            vx, vz, ax, az = work[p, W_VX], work[p, W_VZ], work[p, W_AX], work[p, W_AZ]
            w_p = work[p, W_W]
        # The joint's frame F on the parent: R(phi) t = (c tx + s tz, -s tx + c tz).
        c, s = np.cos(phi_p), np.sin(phi_p)
        phi_f = phi_p + f[PHI_PF]
        rx, rz = c * f[T_PF_X] + s * f[T_PF_Z], -s * f[T_PF_X] + c * f[T_PF_Z]  # F - parent
        work[k, W_TRANSLATING] = 0.0
        if links_i[k, KIND] == PRISMATIC:
            c, s = np.cos(phi_f), np.sin(phi_f)
            dx, dz = c * f[AXIS_X] + s * f[AXIS_Z], -s * f[AXIS_X] + c * f[AXIS_Z]
            phi_j, w_k = phi_f, w_p
            if p < 0 or work[p, W_TRANSLATING] > 0.0:  # the base: O moves along (docstring)
                work[k, W_TRANSLATING] = 1.0
                shift_x, shift_z = shift_x + dx * qk, shift_z + dz * qk
            else:
                rx, rz = rx + dx * qk, rz + dz * qk
            # v_J = v_p + w_p x r + d q', a_J = a_p - w_p^2 r + 2 w_p x (d q')
            jvx, jvz = vx + w_p * rz + dx * vk, vz - w_p * rx + dz * vk
            jax = ax - w_p * w_p * rx + 2.0 * w_p * dz * vk
            jaz = az - w_p * w_p * rz - 2.0 * w_p * dx * vk
            work[k, W_DX], work[k, W_DZ] = dx, dz
        else:  # revolute about s y through F's origin
            phi_j, w_k = phi_f + f[AXIS_X] * qk, w_p + f[AXIS_X] * vk
            jvx, jvz = vx + w_p * rz, vz - w_p * rx
            jax, jaz = ax - w_p * w_p * rx, az - w_p * w_p * rz
            work[k, W_DX], work[k, W_DZ] = f[AXIS_X], 0.0
        jx, jz = px + rx, pz + rz
        work[k, W_JX], work[k, W_JZ] = jx, jz
        # The link's frame: origin J + R(phi_j) t_c; its rates from J's.
        c, s = np.cos(phi_j), np.sin(phi_j)
        rx, rz = c * f[T_C_X] + s * f[T_C_Z], -s * f[T_C_X] + c * f[T_C_Z]
        phi = phi_j + f[PHI_C]
        work[k, W_PHI], work[k, W_W] = phi, w_k
        work[k, W_X], work[k, W_Z] = jx + rx, jz + rz
        work[k, W_VX], work[k, W_VZ] = jvx + w_k * rz, jvz - w_k * rx
        work[k, W_AX], work[k, W_AZ] = jax - w_k * w_k * rx, jaz - w_k * w_k * rz
        # The body: c - J = (ex, ez).
        mass = f[MASS]
        total += mass
        c, s = np.cos(phi), np.sin(phi)
        ex, ez = rx + c * f[COM_X] + s * f[COM_Z], rz - s * f[COM_X] + c * f[COM_Z]
        fx, fz = mass * (jax - w_k * w_k * ex), mass * (jaz - w_k * w_k * ez)
        work[k, W_M], work[k, W_HX], work[k, W_HZ] = mass, mass * ex, mass * ez
        work[k, W_I] = f[I_YY] + mass * (ex * ex + ez * ez)
        work[k, W_FX], work[k, W_FZ], work[k, W_N] = fx, fz, ez * fx - ex * fz
    # Inward, children first (link k's subtree is complete when k is reached).
    M_t[:, :] = 0.0  # (symmetric: M_t is M, written as such below)
    M = M_t
    gx, gz = gravity[0], gravity[1]
    for k in range(n - 1, -1, -1):
        mass, hx, hz, inertia = work[k, W_M], work[k, W_HX], work[k, W_HZ], work[k, W_I]
        jx, jz, dx, dz = work[k, W_JX], work[k, W_JZ], work[k, W_DX], work[k, W_DZ]
        k_v = links_i[k, V_INDEX]
        prismatic = links_i[k, KIND] == PRISMATIC
        # CRBA's M_kk and (RNEA) C v - tau_g; the COM's column: the subtree's COM velocity
        # times its share of the mass.
        if prismatic:
            M[k_v, k_v] = mass * (dx * dx + dz * dz) + links_f[k, REFLECTED]
            Cv = dx * work[k, W_FX] + dz * work[k, W_FZ]
            bias[k_v] = Cv - mass * (dx * gx + dz * gz)
            J_com_t[k_v, 0], J_com_t[k_v, 1] = mass * dx / total, mass * dz / total
        else:  # dx is s
            M[k_v, k_v] = inertia + links_f[k, REFLECTED]
            bias[k_v] = dx * work[k, W_N] - dx * (hz * gx - hx * gz)
            J_com_t[k_v, 0], J_com_t[k_v, 1] = dx * hz / total, -dx * hx / total
        # CRBA's M_ik up the path.
        i = links_i[k, PARENT]
        while i >= 0:
            i_v = links_i[i, V_INDEX]
            ox, oz = jx - work[i, W_JX], jz - work[i, W_JZ]  # J_k - J_i
            di_x, di_z = work[i, W_DX], work[i, W_DZ]
            if prismatic:
                if links_i[i, KIND] == PRISMATIC:
                    value = mass * (di_x * dx + di_z * dz)
                else:  # s_i ((c - J_i) x m d)_y
                    rx, rz = hx + mass * ox, hz + mass * oz
                    value = di_x * (rz * dx - rx * dz)
            elif links_i[i, KIND] == PRISMATIC:  # s_k d_i . (y x h)
                value = dx * (di_x * hz - di_z * hx)
            else:  # s_i s_k (I + (J_k - J_i) . h)
                value = di_x * dx * (inertia + ox * hx + oz * hz)
            M[i_v, k_v] = value
            M[k_v, i_v] = value
            i = links_i[i, PARENT]
        p = links_i[k, PARENT]
        if p >= 0:  # the subtree into its parent's, about the parent's J
            ox, oz = jx - work[p, W_JX], jz - work[p, W_JZ]
            fx, fz = work[k, W_FX], work[k, W_FZ]
            work[p, W_M] += mass
            work[p, W_I] += inertia + 2.0 * (ox * hx + oz * hz) + mass * (ox * ox + oz * oz)
            work[p, W_HX] += hx + mass * ox
            work[p, W_HZ] += hz + mass * oz
            work[p, W_N] += work[k, W_N] + oz * fx - ox * fz
            work[p, W_FX] += fx
            work[p, W_FZ] += fz
        else:  # the root: the whole robot (one root: a planar base)
            com[0] = jx + hx / mass + shift_x
            com[1] = jz + hz / mass + shift_z
            com_bias[0], com_bias[1] = work[k, W_FX] / mass, work[k, W_FZ] / mass
    J[:, :] = 0.0
    for i in range(ns):
        b = sole_link[i]
        phi, w_b = work[b, W_PHI], work[b, W_W]
        c, s = np.cos(phi), np.sin(phi)
        rx = c * soles_f[i, 1] + s * soles_f[i, 2]
        rz = -s * soles_f[i, 1] + c * soles_f[i, 2]
        px, pz = work[b, W_X] + rx, work[b, W_Z] + rz
        poses[i, 0], poses[i, 1] = px + shift_x, pz + shift_z
        poses[i, 2] = -(phi + soles_f[i, 0])  # the pitch turns about -y
        j = b
        while j >= 0:  # revolute: s y x (P - J) = s (P_z - J_z, J_x - P_x); prismatic: d
            j_v = links_i[j, V_INDEX]
            if links_i[j, KIND] == PRISMATIC:
                J[3 * i, j_v], J[3 * i + 1, j_v] = work[j, W_DX], work[j, W_DZ]
            else:
                sj = work[j, W_DX]
                J[3 * i, j_v] = sj * (pz - work[j, W_JZ])
                J[3 * i + 1, j_v] = -sj * (px - work[j, W_JX])
                J[3 * i + 2, j_v] = sj
            j = links_i[j, PARENT]
        Jdv[3 * i] = work[b, W_AX] - w_b * w_b * rx
        Jdv[3 * i + 1] = work[b, W_AZ] - w_b * w_b * rz
        Jdv[3 * i + 2] = 0.0
