"""The human-inspired outputs of eq. (50), their Jacobians, and the inverse of the output map.

Outputs (the set of the authors' code, KennethChao/Amber3_FlatFeet `calcOutputs.m`: stance knee,
non-stance knee, torso angle, linearized non-stance slope, non-stance foot; the chapter lists
six outputs for the 7-link robot without naming them):

    y1 = p_hip_dot - v_hip                        relative degree one
    y2 = y2^a(q) - y2^d(tau(q), alpha)            relative degree two, five rows (OUTPUT_NAMES)
    tau(q) = (p_hip(q) - p_hip^+) / v_hip         the chapter's rho(theta)

Every angle turns about -y (model_params.py): a link's absolute angle is the base pitch plus the
joint angles down to it, positive moving its lower end forward. With a_st, a_ss (stance thigh,
shin), a_nt, a_ns, a_nf (non-stance thigh, shin, foot) and thigh / shin lengths Lt, Ls:

    p_hip       = -(Lt a_st + Ls a_ss)                linearized hip x over the stance ankle
    stance_knee = a_ss - a_st                         (the knee joint)
    swing_knee  = a_ns - a_nt
    torso       = base pitch
    swing_slope = (Lt a_nt + Ls a_ns) / (Lt + Ls)     linearized swing-ankle x offset from the
                                                      hip over the leg length (the chapter and
                                                      the source leave it undefined)
    swing_foot  = a_nf                                swing foot pitch (0 = flat)

All of them are linear in q, so y2^a and p_hip have constant Jacobians and J-dot-v comes only
from the phase: J2 = C2 - y2d'(tau) c_p / v_hip and Jdot_v2 = -y2d''(tau) (c_p v / v_hip)^2.
With the stance foot flat (a_sf = 0) the six rows plus the flat foot are a square linear map of
the seven angles (pitch and six joints): the inverse of the output map is one exact solve.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_biped.human_inspired.cwf import cwf, cwf_ddot, cwf_dot
from drake_biped.human_inspired.geometry import BipedGeometry
from drake_biped.model_params import LEGS
from drake_biped.plant import RobotIndices

OUTPUT_NAMES = ("stance_knee", "swing_knee", "torso", "swing_slope", "swing_foot")
NUM_OUTPUTS = len(OUTPUT_NAMES)


def other_leg(leg: str) -> str:
    return LEGS[1 - LEGS.index(leg)]


@dataclasses.dataclass(frozen=True)
class PhaseParams:
    """What the desired outputs depend on: alpha of eq. (49), v_hip and p_hip^+."""

    alpha: np.ndarray  # (5, 5): one CWF per row, in OUTPUT_NAMES order (cwf.py convention)
    v_hip: float  # desired hip velocity [m/s]
    p_hip_plus: float  # linearized hip x over the stance ankle at the start of a step [m]

    def tau(self, p_hip: float) -> float:
        return (p_hip - self.p_hip_plus) / self.v_hip


@dataclasses.dataclass
class HumanOutputValues:
    """The outputs of eq. (50) at one state, with Jacobians for y_dot = J v,
    y_ddot = J v_dot + Jdot_v."""

    tau: float  # phase [s]
    tau_dot: float  # [1] (1 on the ideal gait)
    y1: float  # p_hip_dot - v_hip [m/s]
    J1: np.ndarray  # (nv,): y1_dot = J1 v_dot (Jdot_v of y1 is zero: p_hip is linear in q)
    y2: np.ndarray  # (5,) actual minus desired
    J2: np.ndarray  # (5, nv), including the phase dependence of the desired outputs
    Jdot_v2: np.ndarray  # (5,)
    y2_actual: np.ndarray  # (5,)
    y2_desired: np.ndarray  # (5,)


@dataclasses.dataclass
class SurfaceState:
    """A state on the partial zero dynamics surface (eq. 51) with the stance sole flat."""

    q: np.ndarray
    v: np.ndarray
    vdot: np.ndarray  # the accelerations for the given p_hip_ddot (stance sole at rest)


class HumanOutputs:
    """The output map of eq. (50) for one model, for either stance leg.

    Args:
        geometry: the model's segment lengths (geometry.read_geometry).
        indices: where the plant keeps its coordinates (plant.robot_indices).
    """

    def __init__(self, geometry: BipedGeometry, indices: RobotIndices):
        self.geometry = geometry
        self.indices = indices
        self._rows = {leg: self._linear_rows(leg) for leg in LEGS}
        self._inverse = {}
        for leg in LEGS:
            angles = self._angle_columns()
            square = np.vstack([self._rows[leg][:, angles], self.foot_row(leg)[angles]])
            self._inverse[leg] = np.linalg.inv(square)

    # --- the linear maps ------------------------------------------------------------------
    def _angle_columns(self) -> list[int]:
        return [self.indices.base_pitch, *self.indices.joint_q]

    def _leg_q(self, leg: str) -> tuple[int, int, int]:
        k = LEGS.index(leg)
        return tuple(self.indices.joint_q[3 * k : 3 * k + 3])

    def _link_rows(self, leg: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows giving the absolute thigh, shin and foot angles of `leg` from q."""
        nq = self.indices.nq
        hip, knee, ankle = self._leg_q(leg)
        thigh = np.zeros(nq)
        thigh[[self.indices.base_pitch, hip]] = 1.0
        shin = thigh.copy()
        shin[knee] = 1.0
        foot = shin.copy()
        foot[ankle] = 1.0
        return thigh, shin, foot

    def _linear_rows(self, stance: str) -> np.ndarray:
        """(6, nq): rows [p_hip; y2^a] of the module docstring."""
        lt, ls = self.geometry.thigh, self.geometry.shin
        st, ss, _ = self._link_rows(stance)
        nt, ns, nf = self._link_rows(other_leg(stance))
        torso = np.zeros(self.indices.nq)
        torso[self.indices.base_pitch] = 1.0
        return np.vstack(
            [-(lt * st + ls * ss), ss - st, ns - nt, torso, (lt * nt + ls * ns) / (lt + ls), nf]
        )

    def hip_row(self, stance: str) -> np.ndarray:
        """c_p: p_hip = c_p q and p_hip_dot = c_p v (constant; do not modify)."""
        return self._rows[stance][0]

    def foot_row(self, leg: str) -> np.ndarray:
        """The row giving `leg`'s absolute foot pitch from q (0 = flat)."""
        return self._link_rows(leg)[2]

    def actual_rows(self, stance: str) -> np.ndarray:
        """C2: y2^a = C2 q (constant; do not modify)."""
        return self._rows[stance][1:]

    # --- eq. (50) -------------------------------------------------------------------------
    def evaluate(
        self, q: np.ndarray, v: np.ndarray, stance: str, params: PhaseParams
    ) -> HumanOutputValues:
        c_p, C2 = self.hip_row(stance), self.actual_rows(stance)
        tau = params.tau(c_p @ q)
        tau_dot = (c_p @ v) / params.v_hip
        d, d1, d2 = cwf(params.alpha, tau), cwf_dot(params.alpha, tau), cwf_ddot(params.alpha, tau)
        y2a = C2 @ q
        return HumanOutputValues(
            tau=tau,
            tau_dot=tau_dot,
            y1=c_p @ v - params.v_hip,
            J1=c_p,
            y2=y2a - d,
            J2=C2 - np.outer(d1, c_p) / params.v_hip,
            Jdot_v2=-d2 * (tau_dot * tau_dot),
            y2_actual=y2a,
            y2_desired=d,
        )

    # --- the inverse map on the surface (stance foot flat) ------------------------------------
    def surface_state(
        self,
        tau: float,
        p_hip_dot: float,
        stance: str,
        params: PhaseParams,
        stance_sole_x: float = 0.0,
        p_hip_ddot: float = 0.0,
    ) -> SurfaceState:
        """The state on PZ_alpha (eq. 51: y2 = 0, y2_dot = 0) at phase `tau` and hip velocity
        `p_hip_dot`, with the stance sole flat at (stance_sole_x, 0) and at rest, and its
        accelerations for `p_hip_ddot` (y2_ddot = 0, stance sole acceleration zero). One 7x7
        solve per order."""
        q, v, vdot = self.surface_states(
            np.array([tau]), p_hip_dot, stance, params, stance_sole_x, p_hip_ddot
        )
        return SurfaceState(q=q[0], v=v[0], vdot=vdot[0])

    def surface_states(
        self,
        tau: np.ndarray,
        p_hip_dot: float,
        stance: str,
        params: PhaseParams,
        stance_sole_x: float = 0.0,
        p_hip_ddot: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """surface_state at each phase of `tau` (n,): (q, v, vdot), each (n, nq)."""
        idx, g = self.indices, self.geometry
        inv = self._inverse[stance]
        alpha, vh = params.alpha, params.v_hip
        tau = np.asarray(tau)[:, None]  # float or AutoDiffXd (phzd's exact gradients)
        n = tau.shape[0]
        tau_dot, tau_ddot = p_hip_dot / vh, p_hip_ddot / vh
        d, d1, d2 = cwf(alpha, tau), cwf_dot(alpha, tau), cwf_ddot(alpha, tau)  # (n, 5)
        ones, zero = np.ones((n, 1)), np.zeros((n, 1))
        p_hip = params.p_hip_plus + vh * tau
        ang = np.hstack([p_hip, d, zero]) @ inv.T
        ang_dot = np.hstack([p_hip_dot * ones, d1 * tau_dot, zero]) @ inv.T
        tau_dot2 = tau_dot * tau_dot  # not ** 2: AutoDiffXd's pow has a 0/0 derivative at 0
        ang_ddot = np.hstack([p_hip_ddot * ones, d2 * tau_dot2 + d1 * tau_ddot, zero]) @ inv.T
        cols = self._angle_columns()
        dtype = ang_ddot.dtype
        q = np.zeros((n, idx.nq), dtype)
        v, vdot = np.zeros((n, idx.nv), dtype), np.zeros((n, idx.nv), dtype)
        q[:, cols], v[:, cols], vdot[:, cols] = ang, ang_dot, ang_ddot
        # The hip from the stance ankle, exactly (the linearization is only in the outputs).
        st, ss, _ = self._link_rows(stance)
        hip_pos = np.tile([stance_sole_x, g.ankle_height], (n, 1))
        hip_vel, hip_acc = np.zeros((n, 2)), np.zeros((n, 2))
        for length, row in ((g.thigh, st), (g.shin, ss)):
            a, a_dot, a_ddot = (q @ row)[:, None], (v @ row)[:, None], (vdot @ row)[:, None]
            dir_ = np.hstack([np.sin(a), -np.cos(a)])
            perp = np.hstack([np.cos(a), np.sin(a)])
            hip_pos = hip_pos - length * dir_
            hip_vel = hip_vel - length * perp * a_dot
            hip_acc = hip_acc - length * (perp * a_ddot - dir_ * (a_dot * a_dot))
        base = [idx.base_x, idx.base_z]
        q[:, base], v[:, base], vdot[:, base] = hip_pos, hip_vel, hip_acc
        return q, v, vdot
