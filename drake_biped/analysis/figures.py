"""Figures of a run (PNG), drawn from its log with matplotlib's Agg backend.

A long record has far more samples than a figure has pixels (a 100-step walk: 300k per line on
some 800 pixels): every time series is drawn `decimate`d, each of PLOT_BUCKETS equal runs of
samples cut to its minimum, its maximum and its first NaN (a gap stays a gap), in time order,
so that every extremum is drawn and the line looks the same at a fraction of the points; the
desired joint angles (a Newton solve each) are computed on at most DESIRED_POINTS samples.
"""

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

PLOT_BUCKETS = 2000  # per plotted series: over twice a figure's width in pixels at dpi 110
DESIRED_EVERY = 20  # the desired joint configurations of every 20th sample (a Newton solve each)
DESIRED_POINTS = 4000  # of them per record, at most: every 40th, 60th, ... sample on long logs


def decimate(t: np.ndarray, y: np.ndarray, buckets: int = PLOT_BUCKETS):
    """(t, y) cut to the minimum, the maximum and the first NaN of each of `buckets` equal runs
    of samples, in time order (3 points a run); a series of at most 3 `buckets` points as it
    is. A line through them covers the same pixels as the whole series at a figure's
    resolution: extrema are kept, and a NaN gap stays (to within a run)."""
    n = len(t)
    k = -(-n // buckets)  # samples per run
    if k <= 3:
        return t, y
    runs = -(-n // k)
    y_runs = np.pad(y, (0, runs * k - n), mode="edge").reshape(runs, k)
    nan = np.isnan(y_runs)
    low = np.argmin(np.where(nan, np.inf, y_runs), axis=1)  # an all-NaN run: its first, NaN
    high = np.argmax(np.where(nan, -np.inf, y_runs), axis=1)
    gap = np.where(nan.any(axis=1), np.argmax(nan, axis=1), low)
    local = np.sort(np.stack([low, high, gap], axis=1), axis=1)
    index = np.minimum((local + k * np.arange(runs)[:, None]).ravel(), n - 1)
    return t[index], y[index]


def decimate_band(t: np.ndarray, lo: np.ndarray, hi: np.ndarray, buckets: int = PLOT_BUCKETS):
    """(t, lo, hi) of a band (fill_between) cut to each run's lowest lo and highest hi, held
    from the run's first to its last sample (NaN where the run has none); as it is when short."""
    n = len(t)
    k = -(-n // buckets)
    if k <= 2:
        return t, lo, hi
    runs = -(-n // k)

    def runs_of(x):
        return np.pad(x, (0, runs * k - n), mode="edge").reshape(runs, k)

    low = np.where(np.isnan(runs_of(lo)), np.inf, runs_of(lo)).min(axis=1)
    high = np.where(np.isnan(runs_of(hi)), -np.inf, runs_of(hi)).max(axis=1)
    low, high = np.where(np.isinf(low), np.nan, low), np.where(np.isinf(high), np.nan, high)
    first = k * np.arange(runs)
    ends = np.stack([t[first], t[np.minimum(first + k - 1, n - 1)]], axis=1).ravel()
    return ends, np.repeat(low, 2), np.repeat(high, 2)


def _line(ax, t: np.ndarray, y: np.ndarray, *args, **kwargs):
    """ax.plot of the series `decimate`d."""
    return ax.plot(*decimate(np.asarray(t), np.asarray(y)), *args, **kwargs)


def save_figure(fig, path: Path) -> None:
    """`fig` laid out, written to `path` (PNG, 110 dpi: the records' figures) and closed."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_com(t: np.ndarray, com: np.ndarray, path: Path, title: str) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, k, label in zip(axes, (0, 1), ("COM x [mm]", "COM z [mm]"), strict=True):
        _line(ax, t, 1e3 * (com[:, k] - com[0, k]))
        ax.set_ylabel(label + " - initial")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    save_figure(fig, path)


def plot_torques(log: RunLog, path: Path, limit: float | None = None) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, name in enumerate(log.u_names):
        _line(ax, log.t, log.u[:, k], label=name.removesuffix("_motor"), lw=1)
    if limit is not None:
        for sign in (-1, 1):
            ax.axhline(sign * limit, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.set_title("Joint torques (chapter Fig. 2)")
    ax.legend(ncol=3, fontsize=8)
    ax.grid(True, alpha=0.3)
    save_figure(fig, path)


def plot_ground_reaction(log: RunLog, path: Path) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    for i, label in enumerate(("Fx [N]", "Fz [N]", "My about sole [N m]")):
        for k, leg in enumerate(LEGS):
            _line(axes[i], log.t, log.foot_wrench[:, k, i], label=leg, lw=1)
        axes[i].set_ylabel(label)
        axes[i].grid(True, alpha=0.3)
    axes[0].legend()
    axes[0].set_title("Ground reaction forces from the plant's contact results (chapter Fig. 3)")
    axes[-1].set_xlabel("t [s]")
    save_figure(fig, path)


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
    save_figure(fig, path)


def plot_joint_angles(log: RunLog, path: Path, desired=None) -> None:
    """Chapter Fig. 1 (right); `desired`: (sample indices, configurations) the controller asked
    for (desired_joints.py)."""
    joints = [k for k, name in enumerate(log.q_names) if not name.startswith("base")]
    fig, axes = plt.subplots(len(joints) // 2, 2, figsize=(9, 7), sharex=True)
    for ax, k in zip(axes.T.flat, joints, strict=True):
        _line(ax, log.t, log.q[:, k], label="actual", lw=1)
        if desired is not None:
            indices, q_desired = desired
            _line(ax, log.t[indices], q_desired[:, k], "--", label="desired", lw=1)
        ax.set_ylabel(f"{log.q_names[k].removesuffix('_q')} [rad]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Joint angles (chapter Fig. 1, right)")
    save_figure(fig, path)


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
    ax.fill_between(
        *decimate_band(log.t, lo, hi), color="0.85", label="support polygon (soles in contact)"
    )
    reference = log.extra.get("zmp_reference")
    if reference is not None:
        _line(ax, log.t, reference[:, 1], "k--", lw=0.8, label="MPC ZMP bounds")
        _line(ax, log.t, reference[:, 2], "k--", lw=0.8)
        _line(ax, log.t, reference[:, 0], color="tab:orange", lw=1.2, label="planned ZMP (LIPM)")
    _line(ax, log.t, zmp, color="tab:blue", lw=1, label="measured ZMP (contact wrenches)")
    _line(ax, log.t, com[:, 0], color="tab:green", lw=1, label="COM x")
    planned = log.extra.get("com_reference")
    if planned is not None:
        _line(
            ax,
            log.t,
            planned[:, 0],
            ":",
            color="tab:green",
            lw=1.2,
            label="LIPM COM x (com_reference)",
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    ax.set_title("ZMP and COM (chapter Fig. 1, left)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    save_figure(fig, path)


def plot_output_tracking(log: RunLog, path: Path) -> None:
    tracking = log.tracking()
    if not tracking:
        return
    k = len(tracking)
    fig, axes = plt.subplots(k, 2, figsize=(11, 10 * k / 6 + 1), sharex=True, squeeze=False)
    for j, (name, (actual, desired, active)) in enumerate(tracking.items()):
        actual = np.where(active, actual, np.nan)
        desired = np.where(active, desired, np.nan)
        _line(axes[j, 0], log.t, desired, "--", lw=1, label="desired")
        _line(axes[j, 0], log.t, actual, lw=1, label="actual")
        axes[j, 0].set_ylabel(name, fontsize=8)
        _line(axes[j, 1], log.t, actual - desired, lw=1, color="tab:red")
        axes[j, 1].set_ylabel(f"{name} error", fontsize=8)
        for ax in axes[j]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle("Outputs: desired and actual (m, rad); swing entries in single support only")
    save_figure(fig, path)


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
        # every 20th sample, or a multiple of 20: a subset of the samples a short log plots
        every = DESIRED_EVERY * max(1, -(-len(log.t) // (DESIRED_EVERY * DESIRED_POINTS)))
        desired = desired_configurations(
            robot, log.q, log.extra["output_tracking"], log.tracked, log.diagnostic("mode"), every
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
