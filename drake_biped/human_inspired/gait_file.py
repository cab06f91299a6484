"""The optimized gait as a typed YAML file (loaded with yaml_load_typed), and its settings.

A gait is only valid for the model it was optimized for: `load_gait(path, model)` compares the
file's model and the model's segment lengths, sole and mass with the ones the gait records and
raises GaitModelError on any difference.
"""

import dataclasses
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_biped.cli import UserInputError, one_line
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.outputs import NUM_OUTPUTS, OUTPUT_NAMES, PhaseParams
from drake_biped.plant import ModelFileError, resolve_model

GAITS_DIR = Path(__file__).resolve().parents[2] / "models" / "gaits"


class GaitFileError(UserInputError):
    """A gait file is missing or malformed."""


class GaitModelError(GaitFileError):
    """A gait is loaded for a model it was not made for."""


@dataclasses.dataclass
class GaitDesignConfig:
    """The PHZD optimization's settings (phzd.py; stored in the gait file for re-runs)."""

    stance: str = "left"  # the stance leg the outputs are written for (relabelled each step)
    path_samples: int = 21  # phases along the step where the path constraints hold
    cost_samples: int = 26  # phases where the outputs are compared with the human fit
    # cost weight per output, OUTPUT_NAMES order; the human foot is not flat: low weight
    output_weights: list[float] = dataclasses.field(
        default_factory=lambda: [1.0, 1.0, 1.0, 1.0, 0.1]
    )
    v_hip_weight: float = 0.0  # cost weight on (v_hip - human v_hip)^2 [1/(m/s)^2]
    min_normal_force: float = 0.1  # stance normal force, in body weights
    friction: float = 0.7  # friction coefficient of the cone (the CLF-QP's)
    cop_margin: float = 0.01  # CoP at least this far inside the heel and toe [m]
    joint_margin: float = 0.02  # distance to the joint limits [rad]
    torque_fraction: float = 1.0  # of the model's effort limits
    clearance: float = 0.02  # swing heel/toe clearance scale, at mid-step [m]
    min_guard_descent: float = 0.02  # swing sole's downward speed at touchdown [m/s]
    min_step_length: float = 0.1  # swing sole ahead of the stance sole at the guard [m]
    # post- over pre-impact hip velocity, at least; one solve per entry, each warm-started
    # from the previous (staged bounds: the probe's way to a fast gait)
    min_hip_velocity_ratio: list[float] = dataclasses.field(default_factory=lambda: [0.5])
    # The hip acceleration [v_hip per second] the step must allow at the post-impact hip
    # velocity (the stage's min_hip_velocity_ratio): at every path phase, the surface state
    # at that velocity, accelerating so, keeps torques, normal force, friction and CoP within
    # the path's bounds (phzd.py, "recovery"). The controller must win back what the impact
    # takes; with the CoP on the heel bound it cannot (set A, README). 0: no such rows.
    recovery_rate: float = 0.0
    v_hip_bounds: list[float] = dataclasses.field(default_factory=lambda: [0.2, 1.2])  # [m/s]
    step_time_bounds: list[float] = dataclasses.field(default_factory=lambda: [0.3, 0.9])  # [s]
    solver: str = "snopt"  # "snopt" or "ipopt"
    # solver of the cold start's cost-free first stage (phzd.optimize_staged); that stage has
    # no unique answer, so the design file names the solver measured to land on the same
    # feasible point in both CI environments (README, "What converged")
    feasibility_solver: str = "ipopt"
    major_iterations: int = 500
    optimality_tolerance: float = 1e-4
    feasibility_tolerance: float = 1e-6


@dataclasses.dataclass
class Gait:
    """An optimized PHZD gait: the desired outputs' parameters and how they were made."""

    model: str = ""  # the model file it was made for
    model_fingerprint: dict[str, float] = dataclasses.field(default_factory=dict)
    stance: str = "left"  # the stance leg the outputs are written for
    output_names: list[str] = dataclasses.field(default_factory=list)
    alpha: list[list[float]] = dataclasses.field(default_factory=list)  # (5, 5), cwf.py sign
    v_hip: float = 0.0  # desired hip velocity [m/s]
    p_hip_plus: float = 0.0  # linearized hip over the stance ankle at tau = 0 [m]
    step_time: float = 0.0  # tau at the guard [s]
    step_length: float = 0.0  # swing sole ahead of the stance sole at the guard [m]
    hip_velocity_ratio: float = 0.0  # post- over pre-impact hip velocity
    solver: str = ""
    solver_status: str = ""
    cost: float = 0.0
    max_constraint_residual: float = 0.0  # largest violation of any constraint row
    phzd_residual: float = 0.0  # largest |PHZD row| (eq. 52) after the impact
    human_fit: str = ""  # the human fit the cost compared with (models/gaits/...)
    design: GaitDesignConfig = dataclasses.field(default_factory=GaitDesignConfig)

    @property
    def params(self) -> PhaseParams:
        return PhaseParams(
            alpha=np.array(self.alpha, dtype=float), v_hip=self.v_hip, p_hip_plus=self.p_hip_plus
        )


def save_gait(gait: Gait, path: str | Path) -> None:
    header = "# Written by apps/optimize_gait.py (drake_biped.human_inspired.phzd).\n"
    Path(path).write_text(header + yaml_dump_typed(gait))


def load_gait(path: str | Path, model: str | None = None) -> Gait:
    """Loads a gait; with `model`, raises GaitModelError unless the gait was made for it."""
    path = Path(path)
    if not path.is_file():
        raise GaitFileError(f"gait file {str(path)!r} not found")
    try:
        gait = yaml_load_typed(schema=Gait, filename=str(path))
    except (RuntimeError, ValueError, TypeError, AssertionError, yaml.YAMLError) as e:
        raise GaitFileError(f"{path}: {one_line(e)}") from e
    if gait.output_names != list(OUTPUT_NAMES) or np.shape(gait.alpha) != (NUM_OUTPUTS, 5):
        raise GaitFileError(
            f"{path}: expected CWF parameters (5 each) for the outputs {list(OUTPUT_NAMES)}, "
            f"got {gait.output_names} with alpha of shape {np.shape(gait.alpha)}"
        )
    if model is not None:
        check_gait_model(gait, model, source=str(path))
    return gait


def check_gait_model(gait: Gait, model: str, source: str = "gait") -> None:
    try:
        same_file = resolve_model(gait.model) == resolve_model(model)
    except ModelFileError as e:
        raise GaitModelError(f"{source}: {e}") from e
    if not same_file:
        raise GaitModelError(
            f"{source} was optimized for {gait.model!r}, not for {model!r}: "
            "run apps/optimize_gait.py for this model"
        )
    now = read_geometry(model).fingerprint()
    changed = {k: (gait.model_fingerprint.get(k), v) for k, v in now.items()}
    changed = {k: pair for k, pair in changed.items() if pair[0] != pair[1]}
    if changed:
        raise GaitModelError(
            f"{source}: the model {model!r} changed since the gait was optimized "
            f"(recorded, now: {changed}): re-run apps/optimize_gait.py"
        )
