"""The plastic impact map of the swing foot's touchdown, with leg relabelling (the chapter's
reset map Delta_R of eq. 52).

At touchdown the landing sole stops at once (plastic impact) and the old stance foot is free to
lift. With M = D(q) of eq. (47) and J the landing sole's planar Jacobian (rows vx, vz, wy of
robot_model.PLANAR_ROWS), the post-impact velocity v+ and the contact impulse Lambda solve

    [ M  -J^T ] [ v+     ]   [ M v- ]
    [ J   0   ] [ Lambda ] = [ 0    ],

so M (v+ - v-) = J^T Lambda (momentum balance: the impulse is the only external one) and
J v+ = 0. Lambda = (F_x, F_z [N s], M_y [N m s] about +y) acts at the sole point; a flat foot
takes a moment impulse, a point contact (`rows="point"`) does not, and then the angular
momentum about the contact point is conserved. Positions do not change; then the legs swap
labels so the landing leg becomes the stance leg of the next step.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired.autodiff import solve
from drake_biped.plant import RobotIndices

IMPACT_ROWS = {"flat": slice(0, 3), "point": slice(0, 2)}  # of (vx, vz, wy)


@dataclasses.dataclass
class ImpactResult:
    v_plus: np.ndarray  # (nv,) post-impact velocity, labels unchanged
    impulse: np.ndarray  # (3,) or (2,): F_x, F_z [N s] (and M_y [N m s]) at the landing sole


def plastic_impact(
    model: RobotModel, state_minus: np.ndarray, landing_leg: str, rows: str = "flat"
) -> ImpactResult:
    """v+ and the impulse of a plastic impact of `landing_leg`'s sole (rows "flat": the whole
    sole stops; "point": only its sole point's translation)."""
    snapshot = model.evaluate(state_minus)
    return plastic_impact_terms(snapshot.M, snapshot.soles[landing_leg].J, snapshot.v, rows)


def plastic_impact_terms(
    M: np.ndarray, J_landing: np.ndarray, v_minus: np.ndarray, rows: str = "flat"
) -> ImpactResult:
    """The KKT solve of the module docstring from the mass matrix, the landing sole's planar
    Jacobian (vx, vz, wy) and v-; floats or AutoDiffXd (phzd.py's exact gradients)."""
    J = J_landing[IMPACT_ROWS[rows]]
    nv, k = M.shape[0], J.shape[0]
    kkt = np.block([[M, -J.T], [J, np.zeros((k, k))]])
    solution = solve(kkt, np.concatenate([M @ v_minus, np.zeros(k)]))
    return ImpactResult(v_plus=solution[:nv], impulse=solution[nv:])


def relabel(state: np.ndarray, indices: RobotIndices) -> np.ndarray:
    """Swaps the left and right legs' coordinates of x = (q, v) (the model is symmetric), so
    the leg that has just landed takes the old stance leg's label."""
    state = np.asarray(state)
    out = state.copy()
    for offset, cols in ((0, indices.joint_q), (indices.nq, indices.joint_v)):
        left = [offset + c for c in cols[:3]]
        right = [offset + c for c in cols[3:]]
        out[left], out[right] = state[right], state[left]
    return out


def impact_map(
    model: RobotModel, state_minus: np.ndarray, landing_leg: str
) -> tuple[np.ndarray, ImpactResult]:
    """Delta_R: the post-impact state (flat-foot plastic impact of `landing_leg`), relabelled
    so that the landing leg carries the old stance leg's label; and the impact itself."""
    result = plastic_impact(model, state_minus, landing_leg)
    nq = model.indices.nq
    post = np.concatenate([state_minus[:nq], result.v_plus])
    return relabel(post, model.indices), result
