"""An open-loop sanity check of an optimized gait: the ideal step drawn from its inverse
dynamics (joint angles, torques, the stance sole's forces and CoP, swing-foot heights)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped.human_inspired.phzd import GaitDesign, PhzdProblem  # noqa: E402
from drake_biped.plant import JOINT_NAMES  # noqa: E402


def plot_step(problem: PhzdProblem, design: GaitDesign, path: str | Path, samples: int = 101):
    profile = problem.step_profile(design, samples)
    g, idx = problem.geometry, problem.robot.indices
    t = profile.tau
    names = [
        n.replace(problem.stance, "stance").replace(problem.swing, "swing") for n in JOINT_NAMES
    ]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    ax = axes[0, 0]
    for j, name in enumerate(names):
        ax.plot(t, profile.q[:, idx.joint_q[j]], label=name)
    ax.plot(t, profile.q[:, idx.base_pitch], "k--", label="torso")
    ax.set_ylabel("angle [rad]")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[0, 1]
    for j, name in enumerate(names):
        ax.plot(t, profile.u[:, j], label=name)
    limit = g.torque_limit.max()
    ax.axhline(limit, color="k", lw=0.5), ax.axhline(-limit, color="k", lw=0.5)
    ax.set_ylabel("inverse-dynamics torque [N m]")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1, 0]
    weight = problem.weight
    ax.plot(t, profile.wrench[:, 1] / weight, label="F_z / weight")
    ax.plot(t, profile.wrench[:, 0] / weight, label="F_x / weight")
    ax.plot(t, problem.config.friction * profile.wrench[:, 1] / weight, "k:", label="friction cone")
    ax.plot(t, -problem.config.friction * profile.wrench[:, 1] / weight, "k:")
    ax.set_ylabel("stance sole force [body weights]")
    ax.set_xlabel("tau [s]")
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    ax.plot(t, 100 * profile.cop, label="stance CoP x [cm]")
    ax.axhline(100 * g.toe, color="k", lw=0.5), ax.axhline(-100 * g.heel, color="k", lw=0.5)
    ax.plot(t, 100 * profile.swing_heel_z, label="swing heel z [cm]")
    ax.plot(t, 100 * profile.swing_toe_z, label="swing toe z [cm]")
    ax.set_ylabel("[cm] (sole limits in black)")
    ax.set_xlabel("tau [s]")
    ax.legend(fontsize=7)
    for a in axes.ravel():
        a.grid(True, alpha=0.3)
    fig.suptitle(
        f"{Path(problem.model).stem}: ideal step, v_hip {design.v_hip:.3f} m/s, "
        f"T {design.step_time:.3f} s (open loop, inverse dynamics)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return np.max(np.abs(profile.u))
