"""Figures of a run (PNG), drawn from its log with matplotlib's Agg backend."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pydrake.multibody.plant import MultibodyPlant  # noqa: E402

from drake_biped.model_params import LEGS  # noqa: E402
from drake_biped.records import RunLog, com_trajectory  # noqa: E402
from drake_biped.scenario import Scenario  # noqa: E402


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_com(t: np.ndarray, com: np.ndarray, path: Path, title: str) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, k, label in zip(axes, (0, 1), ("COM x [mm]", "COM z [mm]"), strict=True):
        ax.plot(t, 1e3 * (com[:, k] - com[0, k]))
        ax.set_ylabel(label + " - initial")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    _save(fig, path)


def plot_torques(log: RunLog, path: Path, limit: float | None = None) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, name in enumerate(log.u_names):
        ax.plot(log.t, log.u[:, k], label=name.removesuffix("_motor"), lw=1)
    if limit is not None:
        for sign in (-1, 1):
            ax.axhline(sign * limit, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.set_title("Joint torques (chapter Fig. 2)")
    ax.legend(ncol=3, fontsize=8)
    ax.grid(True, alpha=0.3)
    _save(fig, path)


def plot_ground_reaction(log: RunLog, path: Path) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    for i, label in enumerate(("Fx [N]", "Fz [N]", "My about sole [N m]")):
        for k, leg in enumerate(LEGS):
            axes[i].plot(log.t, log.foot_wrench[:, k, i], label=leg, lw=1)
        axes[i].set_ylabel(label)
        axes[i].grid(True, alpha=0.3)
    axes[0].legend()
    axes[0].set_title("Ground reaction forces from the plant's contact results (chapter Fig. 3)")
    axes[-1].set_xlabel("t [s]")
    _save(fig, path)


def plot_ticks(log: RunLog, path: Path) -> None:
    ticks = 1e6 * log.diagnostic("tick_time")[1:]
    solves = 1e6 * log.diagnostic("qp_solve_time")[1:]
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.linspace(0, max(np.percentile(ticks, 99.5), 1.0), 60)
    tick_label = f"controller tick (median {np.median(ticks):.0f} us)"
    ax.hist(ticks, bins=bins, alpha=0.7, label=tick_label)
    ax.hist(solves, bins=bins, alpha=0.7, label=f"QP solver (median {np.median(solves):.0f} us)")
    ax.set_xlabel("wall time [us]")
    ax.set_ylabel("ticks")
    ax.legend()
    ax.set_title("Controller timing")
    _save(fig, path)


def plot_joint_angles(log: RunLog, path: Path, desired: np.ndarray | None = None) -> None:
    joints = [k for k, name in enumerate(log.q_names) if not name.startswith("base")]
    fig, axes = plt.subplots(len(joints) // 2, 2, figsize=(9, 7), sharex=True)
    for ax, k in zip(axes.T.flat, joints, strict=True):
        ax.plot(log.t, log.q[:, k], label="actual", lw=1)
        if desired is not None:
            ax.plot(log.t, desired[:, k], "--", label="desired", lw=1)
        ax.set_ylabel(f"{log.q_names[k].removesuffix('_q')} [rad]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Joint angles (chapter Fig. 1, right)")
    _save(fig, path)


def save_all(scenario: Scenario, plant: MultibodyPlant, log: RunLog, output_dir: Path) -> None:
    if len(log.t) < 2:
        return
    com = com_trajectory(plant, log.q)
    plot_com(log.t, com, output_dir / "com.png", f"COM of {scenario.name}")
    plot_torques(log, output_dir / "torques.png", scenario.controller.qp.torque_limit)
    plot_ground_reaction(log, output_dir / "ground_reaction.png")
    plot_joint_angles(log, output_dir / "joint_angles.png")
    plot_ticks(log, output_dir / "tick_times.png")
