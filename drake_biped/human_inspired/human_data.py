"""Human walking data to CWF parameters: "a low dimensional representation of human walking".

Winter's normal gait (one stride from right heel strike, joint angles per leg; see the data's
README) is turned into the human-inspired outputs of outputs.py with the robot's own segment
lengths, over one step (0-50 % of the stride, right leg in stance, left leg swinging): Winter's
hip flexion, knee angle (flexion negative) and dorsiflexion map onto the robot's hip, knee and
ankle with no sign change, and the pelvis is taken upright (the data has no trunk angle). One
CWF (eq. 49) is fitted per output by separable least squares: for fixed (alpha2, alpha4) the
CWF is linear in (alpha1, alpha3, alpha5), so a grid over (alpha2, alpha4) gives the starting
point and Levenberg-Marquardt refines all five. The hip moves nearly linearly in time: a line
through p_hip(t) gives the human's v_hip and p_hip^+.
"""

import csv
import dataclasses
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_biped.human_inspired.cwf import cwf, cwf_param_jacobian
from drake_biped.human_inspired.geometry import BipedGeometry
from drake_biped.human_inspired.outputs import NUM_OUTPUTS, OUTPUT_NAMES

WINTER_SOURCE = (
    'D. A. Winter, "Biomechanics and Motor Control of Human Gait", normal gait tables (mean over '
    "one stride; participant 1.62 m, 56.7 kg, 1.325 m/s), as packaged in mad-lab-fau/"
    "BioMAC-Sim-Toolbox data/Walking/Winter_normal.mat (Apache-2.0)"
)
WINTER_STRIDE_TIME = 1.1396  # [s] (the data's README)


class HumanDataError(ValueError):
    """The data file is missing or lacks a column the fit needs."""


@dataclasses.dataclass
class StrideData:
    """One stride of joint angles [rad] sampled uniformly from right heel strike."""

    t: np.ndarray  # (n,) [s]
    hip: dict[str, np.ndarray]  # "r"/"l" -> (n,)
    knee: dict[str, np.ndarray]
    ankle: dict[str, np.ndarray]


def load_winter_csv(path: str | Path, stride_time: float = WINTER_STRIDE_TIME) -> StrideData:
    path = Path(path)
    if not path.is_file():
        raise HumanDataError(f"human data file {str(path)!r} not found")
    with path.open() as f:
        rows = list(csv.DictReader(f))
    try:
        column = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
        t = column["stride_percent"] / 100.0 * stride_time
        return StrideData(
            t=t,
            **{
                joint: {s: column[f"{name}_{s}_mean_rad"] for s in ("r", "l")}
                for joint, name in (
                    ("hip", "hip_flexion"),
                    ("knee", "knee_angle"),
                    ("ankle", "ankle_angle"),
                )
            },
        )
    except (KeyError, IndexError) as e:
        raise HumanDataError(f"{path}: missing column {e}") from e


def human_outputs(data: StrideData, geometry: BipedGeometry) -> tuple[np.ndarray, np.ndarray]:
    """(p_hip (n,), y2 (5, n)) of one step, 0-50 % of the stride (right stance), with the
    robot's segment lengths; the same formulas as outputs.HumanOutputs with the torso upright."""
    step = data.t <= data.t[0] + 0.5 * WINTER_STRIDE_TIME + 1e-9
    lt, ls = geometry.thigh, geometry.shin
    st, ss = data.hip["r"][step], data.hip["r"][step] + data.knee["r"][step]
    nt = data.hip["l"][step]
    ns = nt + data.knee["l"][step]
    nf = ns + data.ankle["l"][step]
    p_hip = -(lt * st + ls * ss)
    y2 = np.vstack([ss - st, ns - nt, np.zeros_like(st), (lt * nt + ls * ns) / (lt + ls), nf])
    return p_hip, y2


def fit_cwf(
    t: np.ndarray,
    y: np.ndarray,
    alpha2_grid: np.ndarray | None = None,
    alpha4_grid: np.ndarray | None = None,
    iterations: int = 200,
) -> tuple[np.ndarray, float]:
    """Least-squares CWF parameters (5,) for samples y(t), and the RMS fit error."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    span = max(t[-1] - t[0], 1e-9)
    if alpha2_grid is None:
        alpha2_grid = np.linspace(0.5, 4.0 * np.pi, 48) / span
    if alpha4_grid is None:
        alpha4_grid = np.linspace(-4.0, 4.0, 9) / span
    best, best_cost = None, np.inf
    for a2 in alpha2_grid:
        for a4 in alpha4_grid:
            e = np.exp(a4 * t)
            basis = np.column_stack([e * np.cos(a2 * t), e * np.sin(a2 * t), np.ones_like(t)])
            coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
            cost = float(np.sum((basis @ coef - y) ** 2))
            if cost < best_cost:
                best, best_cost = np.array([coef[0], a2, coef[1], a4, coef[2]]), cost
    alpha = _levenberg_marquardt(best, t, y, iterations)
    return alpha, float(np.sqrt(np.mean((cwf(alpha, t) - y) ** 2)))


def _levenberg_marquardt(alpha, t, y, iterations: int) -> np.ndarray:
    damping = 1e-3
    r = cwf(alpha, t) - y
    cost = r @ r
    for _ in range(iterations):
        J = cwf_param_jacobian(alpha, t)
        A = J.T @ J
        step = np.linalg.solve(A + damping * np.diag(np.diag(A) + 1e-12), -J.T @ r)
        trial = alpha + step
        r_trial = cwf(trial, t) - y
        if r_trial @ r_trial < cost:
            alpha, r, cost = trial, r_trial, r_trial @ r_trial
            damping = max(damping / 3.0, 1e-12)
            if np.linalg.norm(step) < 1e-12 * (1.0 + np.linalg.norm(alpha)):
                break
        else:
            damping *= 4.0
            if damping > 1e12:
                break
    return alpha


@dataclasses.dataclass
class HumanFit:
    """CWF parameters fitted to human data for one model's segment lengths (a YAML file)."""

    source: str = ""  # where the data comes from
    model: str = ""  # the model whose segment lengths turned angles into outputs
    output_names: list[str] = dataclasses.field(default_factory=list)  # OUTPUT_NAMES
    alpha: list[list[float]] = dataclasses.field(default_factory=list)  # (5, 5), cwf.py's sign
    rms: list[float] = dataclasses.field(default_factory=list)  # fit error per output [rad]
    fitted: list[bool] = dataclasses.field(default_factory=list)  # False: no data (torso)
    step_time: float = 0.0  # the human's step (0-50 % of the stride) [s]
    v_hip: float = 0.0  # slope of the linear fit of p_hip(t) [m/s]
    p_hip_plus: float = 0.0  # its intercept [m]
    hip_fit_r2: float = 0.0  # R^2 of that line
    samples: int = 0  # data points per output

    def alpha_array(self) -> np.ndarray:
        return np.array(self.alpha, dtype=float)


def fit_human_data(data: StrideData, geometry: BipedGeometry, source: str) -> HumanFit:
    p_hip, y2 = human_outputs(data, geometry)
    t = data.t[: p_hip.size] - data.t[0]
    slope, intercept = np.polyfit(t, p_hip, 1)
    resid = p_hip - (slope * t + intercept)
    r2 = 1.0 - resid @ resid / np.sum((p_hip - p_hip.mean()) ** 2)
    alpha, rms, fitted = [], [], []
    for name, y in zip(OUTPUT_NAMES, y2, strict=True):
        if name == "torso":  # no trunk data: upright, constant (a CWF with zero amplitude)
            alpha.append([0.0, np.pi / t[-1], 0.0, 0.0, 0.0])
            rms.append(0.0)
            fitted.append(False)
            continue
        a, e = fit_cwf(t, y)
        alpha.append([float(x) for x in a])
        rms.append(e)
        fitted.append(True)
    assert len(alpha) == NUM_OUTPUTS
    return HumanFit(
        source=source,
        model=geometry.model,
        output_names=list(OUTPUT_NAMES),
        alpha=alpha,
        rms=[float(x) for x in rms],
        fitted=fitted,
        step_time=float(t[-1]),
        v_hip=float(slope),
        p_hip_plus=float(intercept),
        hip_fit_r2=float(r2),
        samples=int(t.size),
    )


def save_human_fit(fit: HumanFit, path: str | Path) -> None:
    header = "# Written by apps/fit_human_data.py (drake_biped.human_inspired.human_data).\n"
    Path(path).write_text(header + yaml_dump_typed(fit))


def load_human_fit(path: str | Path) -> HumanFit:
    path = Path(path)
    if not path.is_file():
        raise HumanDataError(f"human fit file {str(path)!r} not found")
    return yaml_load_typed(schema=HumanFit, filename=str(path))
