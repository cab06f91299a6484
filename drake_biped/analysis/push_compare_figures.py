"""The chapter's Figs. 5 and 6 for the push comparison (analysis/push_compare.py).

Fig. 5: the outputs of the unperturbed walk (eq. 50: hip velocity and the five CWF outputs),
desired vs actual, both controllers. Fig. 6: torso angle, centroidal angular momentum and hip
velocity over the pushed step and the steps after, desired vs actual, both controllers, on a
time axis from the push's start.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped.analysis.push_compare import UNITS, PushRun, window  # noqa: E402
from drake_biped.analysis.records import RunLog  # noqa: E402

COLORS = {"CLF-K-QP": "C0", "CLF-QP": "C3"}
FIG6 = (("torso", "a) torso angle"), ("angular_momentum", "b) centroidal angular momentum"))
FIG6 += (("hip_velocity", "c) hip velocity"),)


def fig5_outputs(logs: dict[str, RunLog], runs: list[PushRun], path: Path, steps: int = 3):
    """The nominal runs' outputs, desired (dashed) vs actual, over `steps` steps from the
    pushed step's start (the steps the pushed run is pushed on, here unpushed)."""
    names = list(next(iter(logs.values())).tracked)
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 11), sharex=True)
    for run in runs:
        log, signals = logs[run.controller], run.signals["nominal"]
        start = int(np.flatnonzero(signals.steps == run.step)[0])
        later = np.flatnonzero(signals.steps >= run.step + steps)
        end = int(later[0]) if len(later) else len(log.t)
        t = log.t[start:end] - log.t[start]
        tracking = log.tracking()
        for ax, name in zip(axes, names, strict=True):
            a, d, _ = tracking[name]
            color = COLORS.get(run.controller, "k")
            ax.plot(t, d[start:end], "--", color=color, lw=1.0, label=f"{run.controller} d")
            ax.plot(t, a[start:end], color=color, lw=0.8, alpha=0.8, label=f"{run.controller} a")
            unit = "m/s" if name == "hip_velocity" else "rad"
            ax.set_ylabel(f"{name} [{unit}]", fontsize=8)
    axes[0].legend(loc="upper right", fontsize=7, ncol=2)
    axes[-1].set_xlabel(f"t from the start of step {runs[0].step} [s]")
    fig.suptitle("Outputs of the unperturbed walk, desired (d) vs actual (a) (cf. Fig. 5)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig6_push(runs: list[PushRun], path: Path, steps_after: int = 2, before: float = 0.1):
    """The pushed runs' torso, k and hip velocity, desired vs actual, from `before` s before
    the push to the end of the `steps_after`-th step after the pushed one."""
    fig, axes = plt.subplots(len(FIG6), 1, figsize=(8, 8), sharex=True)
    for run in runs:
        s = run.signals["push"]
        start, end = window(s, run.step, run.tau, steps_after)  # from the push
        t0 = s.t[start]
        first = int(np.searchsorted(s.t, t0 - before))
        t = s.t[first:end] - t0
        color = COLORS.get(run.controller, "k")
        for ax, (name, title) in zip(axes, FIG6, strict=True):
            ax.plot(t, s.desired[name][first:end], "--", color=color, lw=1.0)
            ax.plot(t, s.actual[name][first:end], color=color, lw=0.9)
            ax.set_ylabel(f"[{UNITS[name]}]")
            ax.set_title(title, fontsize=9, loc="left")
        for td in s.touchdown_times():
            if s.t[first] <= td <= s.t[end - 1]:
                for ax in axes:
                    ax.axvline(td - t0, color=color, lw=0.6, alpha=0.4)
    for ax in axes:
        ax.axvspan(0.0, runs[0].duration, color="0.85", zorder=0)
    handles = [
        plt.Line2D([], [], color=COLORS.get(r.controller, "k"), ls=ls, label=f"{r.controller} {x}")
        for r in runs
        for ls, x in (("-", "actual"), ("--", "desired"))
    ]
    axes[0].legend(handles=handles, fontsize=7, ncol=2, loc="upper right")
    axes[-1].set_xlabel(
        f"t from the push [s] (grey: the push; thin lines: touchdowns), step {runs[0].step} on"
    )
    fig.suptitle("The pushed step and the steps after: desired vs actual (cf. Fig. 6)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
