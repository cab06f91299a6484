"""Side-by-side figures of compared runs (compare.py): the analogues of the chapter's Figs. 1-3.

compare_zmp.png       Fig. 1 left: measured ZMP (plant's contact wrenches), the controller's
                      LIPM ZMP and its bounds, one panel per run
compare_joints.png    Fig. 1 right: joint angles of the runs overlaid, one panel per joint
compare_tracking.png  output errors (actual - desired) of the runs overlaid
compare_torques.png   Fig. 2: joint torques, one column per run, the whole walk and a zoom
compare_grf.png       Fig. 3: normal and tangential ground reaction forces, one column per run
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pydrake.multibody.plant import MultibodyPlant  # noqa: E402

from drake_biped.analysis import metrics  # noqa: E402
from drake_biped.analysis.compare import ComparedRun  # noqa: E402
from drake_biped.analysis.figures import save_figure  # noqa: E402
from drake_biped.analysis.records import sole_trajectories  # noqa: E402
from drake_biped.control.controller_io import DIAGNOSTICS  # noqa: E402
from drake_biped.model_params import LEGS  # noqa: E402

ZOOM_LENGTH = 1.5  # [s] of the torque zoom, around a lift-off in the middle of the walk


def zoom_window(run: ComparedRun, length: float = ZOOM_LENGTH) -> tuple[float, float]:
    """(t0, t1): `length` s around the lift-off (double -> single support) nearest mid-run."""
    t = run.log.t
    mode = run.log.diagnostics[:, DIAGNOSTICS.index("mode")]
    liftoffs = t[1:][(mode[:-1] == 0) & (mode[1:] != 0)]
    centre = 0.5 * (t[0] + t[-1])
    if len(liftoffs):
        centre = float(liftoffs[np.argmin(np.abs(liftoffs - centre))])
    return centre - 0.4 * length, centre + 0.6 * length


def plot_zmp(runs: list[ComparedRun], plant: MultibodyPlant, path: Path) -> None:
    fig, axes = plt.subplots(len(runs), 1, figsize=(11, 2.8 * len(runs)), sharex=True)
    for ax, run in zip(np.atleast_1d(axes), runs, strict=True):
        log = run.log
        zmp, _ = metrics.measured_zmp(log, sole_trajectories(plant, log.q))
        reference = log.extra.get("zmp_reference")
        if reference is not None:
            ax.fill_between(
                log.t, reference[:, 1], reference[:, 2], color="0.88", label="ZMP bounds"
            )
            ax.plot(log.t, reference[:, 0], color="tab:orange", lw=1.2, label="LIPM ZMP")
        ax.plot(log.t, zmp, color="tab:blue", lw=0.8, label="measured ZMP")
        ax.set_ylabel("x [m]")
        ax.set_title(run.label, fontsize=9)
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8, loc="upper left")
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle("ZMP trajectories (chapter Fig. 1, left)")
    save_figure(fig, path)


def plot_joints(runs: list[ComparedRun], path: Path) -> None:
    log0 = runs[0].log
    joints = [k for k, name in enumerate(log0.q_names) if not name.startswith("base")]
    fig, axes = plt.subplots(len(joints) // 2, 2, figsize=(11, 8), sharex=True)
    for ax, k in zip(axes.T.flat, joints, strict=True):
        for run in runs:
            ax.plot(run.log.t, run.log.q[:, k], lw=0.9, label=run.label)
        ax.set_ylabel(f"{log0.q_names[k].removesuffix('_q')} [rad]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Joint angles (chapter Fig. 1, right)")
    save_figure(fig, path)


def plot_tracking(runs: list[ComparedRun], path: Path) -> None:
    names = list(dict.fromkeys(name for run in runs for name in run.log.tracked))
    k = max(len(names), 1)
    fig, axes = plt.subplots(k, 1, figsize=(11, 10 * k / 6 + 1), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for j, name in enumerate(names):
        for run in runs:
            tracking = run.log.tracking() or {}
            if name not in tracking:
                continue
            actual, desired, active = tracking[name]
            error = np.where(active, actual - desired, np.nan)
            axes[j].plot(run.log.t, error, lw=0.8, label=run.label)
        axes[j].set_ylabel(f"{name} error", fontsize=8)
        axes[j].grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Output errors, actual - desired [m, rad] (only while tracked)")
    save_figure(fig, path)


def plot_torques(runs: list[ComparedRun], path: Path, limit: float | None = None) -> None:
    fig, axes = plt.subplots(2, len(runs), figsize=(5 * len(runs), 7), sharey=True, squeeze=False)
    t0, t1 = zoom_window(runs[0])
    for col, run in enumerate(runs):
        log = run.log
        for row, (lo, hi) in enumerate(((log.t[0], log.t[-1]), (t0, t1))):
            ax = axes[row, col]
            sel = (log.t >= lo) & (log.t <= hi)
            for j, name in enumerate(log.u_names):
                ax.plot(log.t[sel], log.u[sel, j], lw=0.8, label=name.removesuffix("_motor"))
            if limit is not None:
                for sign in (-1, 1):
                    ax.axhline(sign * limit, color="k", ls="--", lw=0.6)
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("t [s]")
        axes[0, col].set_title(run.label, fontsize=9)
        axes[1, col].set_title(f"zoom {t0:.2f}-{t1:.2f} s", fontsize=8)
    axes[0, 0].set_ylabel("torque [N m]")
    axes[1, 0].set_ylabel("torque [N m]")
    axes[0, 0].legend(ncol=2, fontsize=7)
    fig.suptitle("Joint torques (chapter Fig. 2)")
    save_figure(fig, path)


def plot_grf(runs: list[ComparedRun], path: Path) -> None:
    fig, axes = plt.subplots(2, len(runs), figsize=(5 * len(runs), 6), sharex=True, squeeze=False)
    for col, run in enumerate(runs):
        log = run.log
        for row, (i, label) in enumerate(((1, "Fz [N]"), (0, "Fx [N]"))):
            for k, leg in enumerate(LEGS):
                axes[row, col].plot(log.t, log.foot_wrench[:, k, i], lw=0.8, label=leg)
            axes[row, col].set_ylabel(label)
            axes[row, col].grid(True, alpha=0.3)
        axes[0, col].set_title(run.label, fontsize=9)
        axes[1, col].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Ground reaction forces from the plant's contact results (chapter Fig. 3)")
    save_figure(fig, path)


def save_comparison_figures(
    runs: list[ComparedRun], plant: MultibodyPlant, folder: Path, torque_limit: float | None
) -> list[Path]:
    """Writes the five figures into `folder`; returns their paths."""
    folder = Path(folder)
    paths = [folder / f"compare_{n}.png" for n in ("zmp", "joints", "tracking", "torques", "grf")]
    plot_zmp(runs, plant, paths[0])
    plot_joints(runs, paths[1])
    plot_tracking(runs, paths[2])
    plot_torques(runs, paths[3], torque_limit)
    plot_grf(runs, paths[4])
    return paths
