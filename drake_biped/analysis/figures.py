"""Figures of a run (PNG), drawn from its log with matplotlib's Agg backend."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped.analysis import metrics  # noqa: E402
from drake_biped.analysis.desired_joints import desired_configurations  # noqa: E402
from drake_biped.analysis.records import RunLog, log_kinematics  # noqa: E402
from drake_biped.control.robot_model import RobotModel  # noqa: E402
from drake_biped.model_params import LEGS  # noqa: E402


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


def plot_joint_angles(log: RunLog, path: Path, desired=None) -> None:
    """Chapter Fig. 1 (right); `desired`: (sample indices, configurations) the controller asked
    for (desired_joints.py)."""
    joints = [k for k, name in enumerate(log.q_names) if not name.startswith("base")]
    fig, axes = plt.subplots(len(joints) // 2, 2, figsize=(9, 7), sharex=True)
    for ax, k in zip(axes.T.flat, joints, strict=True):
        ax.plot(log.t, log.q[:, k], label="actual", lw=1)
        if desired is not None:
            indices, q_desired = desired
            ax.plot(log.t[indices], q_desired[:, k], "--", label="desired", lw=1)
        ax.set_ylabel(f"{log.q_names[k].removesuffix('_q')} [rad]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Joint angles (chapter Fig. 1, right)")
    _save(fig, path)


def plot_zmp(
    log: RunLog,
    soles: np.ndarray,
    com: np.ndarray,
    support,
    path: Path,
    contact_force: float = metrics.CONTACT_FORCE,
) -> None:
    """Chapter Fig. 1 (left): the ZMP of the plant's contact wrenches against the plan."""
    zmp, in_contact = metrics.measured_zmp(log, soles, contact_force)
    lo, hi = metrics.support_polygon(soles, in_contact, support)
    lo = np.where(np.isfinite(lo), lo, np.nan)
    hi = np.where(np.isfinite(hi), hi, np.nan)
    fig, ax = plt.subplots(figsize=(10, 5))
    ax.fill_between(log.t, lo, hi, color="0.85", label="support polygon (soles in contact)")
    reference = log.extra.get("zmp_reference")
    if reference is not None:
        ax.plot(log.t, reference[:, 1], "k--", lw=0.8, label="MPC ZMP bounds")
        ax.plot(log.t, reference[:, 2], "k--", lw=0.8)
        ax.plot(log.t, reference[:, 0], color="tab:orange", lw=1.2, label="planned ZMP (LIPM)")
    ax.plot(log.t, zmp, color="tab:blue", lw=1, label="measured ZMP (contact wrenches)")
    ax.plot(log.t, com[:, 0], color="tab:green", lw=1, label="COM x")
    planned = log.extra.get("com_reference")
    if planned is not None:
        ax.plot(
            log.t, planned[:, 0], ":", color="tab:green", lw=1.2, label="LIPM COM x (com_reference)"
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    ax.set_title("ZMP and COM (chapter Fig. 1, left)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    _save(fig, path)


def plot_output_tracking(log: RunLog, path: Path) -> None:
    tracking = log.tracking()
    if not tracking:
        return
    k = len(tracking)
    fig, axes = plt.subplots(k, 2, figsize=(11, 10 * k / 6 + 1), sharex=True, squeeze=False)
    for j, (name, (actual, desired, active)) in enumerate(tracking.items()):
        actual = np.where(active, actual, np.nan)
        desired = np.where(active, desired, np.nan)
        axes[j, 0].plot(log.t, desired, "--", lw=1, label="desired")
        axes[j, 0].plot(log.t, actual, lw=1, label="actual")
        axes[j, 0].set_ylabel(name, fontsize=8)
        axes[j, 1].plot(log.t, actual - desired, lw=1, color="tab:red")
        axes[j, 1].set_ylabel(f"{name} error", fontsize=8)
        for ax in axes[j]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle("Outputs: desired and actual (m, rad); swing entries in single support only")
    _save(fig, path)


def save_all(scenario, log: RunLog, output_dir: Path, geometry=None, kinematics=None) -> None:
    """Every figure of a run, from its log and scenario alone: COM, torques, ground reaction,
    joints, timing, the output tracking; walking adds the ZMP (Fig. 1 left).

    Args:
        scenario: the scenario the log ran.
        log: the run's log (RunLog, or records.load_log of a saved log.npz).
        output_dir: where the PNGs go.
        geometry, kinematics: judge.run_geometry(scenario) and records.log_kinematics of the
            log, if already at hand.
    """
    from drake_biped.analysis.judge import run_geometry  # judge imports the diagram builder

    if len(log.t) < 2:
        return
    output_dir = Path(output_dir)
    geometry = geometry or run_geometry(scenario)
    kinematics = kinematics or log_kinematics(geometry.plant, log.q)
    com = kinematics.com
    plot_com(log.t, com, output_dir / "com.png", f"COM of {scenario.name}")
    plot_torques(log, output_dir / "torques.png", scenario.controller.qp.torque_limit)
    plot_ground_reaction(log, output_dir / "ground_reaction.png")
    desired = None
    if "output_tracking" in log.extra:
        robot = RobotModel(log.model_file)  # the controller's model, from the record alone
        desired = desired_configurations(
            robot, log.q, log.extra["output_tracking"], log.tracked, log.diagnostic("mode")
        )
    plot_joint_angles(log, output_dir / "joint_angles.png", desired)
    plot_ticks(log, output_dir / "tick_times.png")
    plot_output_tracking(log, output_dir / "output_tracking.png")
    if geometry.schedule is not None:
        plot_zmp(
            log,
            kinematics.soles,
            com,
            geometry.support,
            output_dir / "zmp.png",
            geometry.contact_force,
        )
