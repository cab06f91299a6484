"""Human-inspired walking judged from its log (tasks/human_walking.py): steps, speed against
v_hip, the limit cycle at touchdown, stance slip and tilt, the outputs' steady-state RMS, and
the figures (the chapter's Fig. 5 analog, joint phase portraits, hip velocity, torques, ground
forces, touchdown-state convergence).

Touchdowns are the ticks where the task's step count (walking_state) rises. A touchdown state
is the pre-impact state at the guard: (q, v) interpolated between the two ticks where the swing
sole's lower corner (heel or toe) first comes down through the ground, within 50 ticks before
the detected touchdown (the foot grazes the ground for some ms before it carries weight). The
detection tick itself depends on that grazing: between steps it moves by a few ticks relative
to the first contact, which with the legs' accelerations near landing changes the joint rates
by several percent (reported too, "at the detection tick"). States are compared with the base
x dropped and the legs relabelled to the gait's stance; their difference to step k+1 (and k+2:
a two-step pattern would hide from k+1) is relative, |x_k+j - x_k| / |x_k|.
"""

import dataclasses

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped.analysis.figures import decimate, save_figure  # noqa: E402
from drake_biped.analysis.records import RunLog  # noqa: E402
from drake_biped.control.robot_model import RobotModel  # noqa: E402
from drake_biped.human_inspired.geometry import read_geometry  # noqa: E402
from drake_biped.human_inspired.impact import relabel  # noqa: E402
from drake_biped.human_inspired.outputs import OUTPUT_NAMES, HumanOutputs  # noqa: E402
from drake_biped.model_params import LEGS  # noqa: E402
from drake_biped.tasks.human_walking import WALKING_STATE  # noqa: E402

TARGETS = {"torso": 0.005, "other_y2": 0.02, "speed": 0.05, "cycle": 0.01, "slip": 0.005}
TARGETS["tilt"] = 0.01
SETTLE_STEPS = 5  # the steady state starts at this touchdown
IMPACT_WINDOW = 0.05  # [s] after a touchdown, left out of slip and tilt (the landing itself)
GUARD_WINDOW = 50  # ticks before a detected touchdown searched for the guard crossing


@dataclasses.dataclass
class HumanWalkingRecord:
    """The measures of one run (numbers, JSON-ready) and the per-step series for figures."""

    summary: dict
    touchdown_times: np.ndarray
    cycle_k1: np.ndarray  # (steps - 1,) relative difference of touchdown states k, k+1
    cycle_k2: np.ndarray  # (steps - 2,) k, k+2
    slip: np.ndarray  # per step: stance sole x range after the impact window [m]
    tilt: np.ndarray  # per step: largest |stance foot pitch| after the impact window [rad]


def _walking(log: RunLog, name: str) -> np.ndarray:
    return log.extra["walking_state"][:, WALKING_STATE.index(name)]


def judge_human_walking(
    log: RunLog, gait, run: dict, zmp_margin: float = 0.01
) -> HumanWalkingRecord:
    """The measures of the issue's done-when for one run (`gait`: the task's gait_file.Gait;
    `zmp_margin`: the task's, to tell when the stance CoP sits on the QP's heel bound)."""
    robot = RobotModel(log.model_file)
    human = HumanOutputs(read_geometry(log.model_file), robot.indices)
    idx = robot.indices
    steps = _walking(log, "steps")
    stance = _walking(log, "stance").astype(int)
    td = np.nonzero(np.diff(steps) > 0)[0] + 1
    t_td = log.t[td]
    x_log = np.hstack([log.q, log.v])
    geometry = read_geometry(log.model_file)

    def corner_z(k, leg):
        x, z, pitch = robot.evaluate(x_log[k]).soles[leg].pose
        return min(z - geometry.heel * np.sin(pitch), z + geometry.toe * np.sin(pitch))

    def guard_state(i):
        """The pre-impact state where the landing sole's lower corner first comes down
        through z = 0 in the GUARD_WINDOW before the detected touchdown (the foot grazes the
        ground for some ms before it carries weight: the first crossing, not a later one)."""
        leg = LEGS[stance[i]]  # the new stance: the foot that landed
        z = [corner_z(k, leg) for k in range(max(i - GUARD_WINDOW, 0), i + 1)]
        for j in range(len(z) - 1):
            if z[j] > 0.0 >= z[j + 1]:
                k = max(i - GUARD_WINDOW, 0) + j
                return x_log[k] + z[j] / (z[j] - z[j + 1]) * (x_log[k + 1] - x_log[k])
        return x_log[i]

    def compared(x, i):  # relabelled to the gait's stance (before the landing), no base x
        if LEGS[stance[i - 1]] != gait.stance:
            x = relabel(x, idx)
        return np.delete(x, idx.base_x)

    states = np.array([compared(guard_state(i), i) for i in td])
    at_tick = np.array([compared(x_log[i], i) for i in td])

    def rel(states, j):
        if len(states) <= j:
            return np.zeros(0)
        d = np.linalg.norm(states[j:] - states[:-j], axis=1)
        return d / np.linalg.norm(states[:-j], axis=1)

    cycle_k1, cycle_k2 = rel(states, 1), rel(states, 2)
    tick_k1, tick_k2 = rel(at_tick, 1), rel(at_tick, 2)
    # Stance sole slip and tilt per step, after each impact window.
    slip, tilt = [], []
    bounds = np.concatenate([td, [len(log.t)]])
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        leg = LEGS[stance[a]]
        keep = np.arange(a, b)[log.t[a:b] >= log.t[a] + IMPACT_WINDOW]
        if len(keep) < 2:
            continue
        xs = [robot.evaluate(np.concatenate([log.q[k], log.v[k]])).soles[leg].pose[0] for k in keep]
        slip.append(float(np.ptp(xs)))
        tilt.append(float(np.max(np.abs(log.q[keep] @ human.foot_row(leg)))))
    slip, tilt = np.array(slip), np.array(tilt)
    # Steady state: from touchdown SETTLE_STEPS on.
    tracking = log.tracking()
    steady = log.t >= t_td[SETTLE_STEPS] if len(td) > SETTLE_STEPS else np.zeros(len(log.t), bool)
    rms = {
        n: float(np.sqrt(np.mean((a - d)[steady] ** 2))) if steady.any() else float("nan")
        for n, (a, d, _) in tracking.items()
    }
    if len(td) > SETTLE_STEPS + 1:
        first, last = td[SETTLE_STEPS], td[-1]
        speed = (log.q[last, idx.base_x] - log.q[first, idx.base_x]) / (log.t[last] - log.t[first])
        steady_steps = slice(SETTLE_STEPS, None)
        step_times = np.diff(t_td)[SETTLE_STEPS:]
    else:
        speed, steady_steps, step_times = float("nan"), slice(0, 0), np.zeros(0)
    failures = float(log.diagnostic("num_failures")[-1])
    fw = log.foot_wrench[np.arange(len(stance)), stance]  # the stance sole's (Fx, Fz, My)
    cop = -fw[:, 2] / np.maximum(fw[:, 1], 1e-9)
    on_heel = np.abs(cop - (zmp_margin - geometry.heel)) < 1e-3
    summary = {
        "steps": int(len(td)),
        "fell": bool(run.get("fell", False)),
        "qp_failures": int(failures),
        "v_hip": gait.v_hip,
        "mean_speed": float(speed),
        "speed_error": float(speed / gait.v_hip - 1.0),
        "mean_step_time": float(np.mean(step_times)) if len(step_times) else float("nan"),
        "gait_step_time": gait.step_time,
        "cycle_k1_max_after_settle": _max(cycle_k1[steady_steps]),
        "cycle_k2_max_after_settle": _max(cycle_k2[steady_steps]),
        "cycle_at_detection_tick_k1_k2_max_after_settle": [
            _max(tick_k1[steady_steps]),
            _max(tick_k2[steady_steps]),
        ],
        "relaxed_fraction_steady": (
            float(np.mean(log.diagnostic("clf_relaxation")[steady] > 1e-6))
            if steady.any()
            else float("nan")
        ),
        "stance_cop_on_heel_bound_fraction_steady": (
            float(np.mean(on_heel[steady])) if steady.any() else float("nan")
        ),
        "relaxed_at_torque_limit_ticks": int(log.diagnostic("relaxed_at_torque_limit").sum()),
        "slip_max": _max(slip),
        "tilt_max": _max(tilt),
        "rms_steady": rms,
        "torque_max": float(np.abs(log.u).max()),
        "fz_max": float(log.foot_wrench[:, :, 1].max()),
    }
    other = max(v for n, v in rms.items() if n in OUTPUT_NAMES and n != "torso")
    summary["meets"] = {
        "steps_no_fall_no_failure": summary["steps"] > 0 and not summary["fell"] and failures == 0,
        "speed_within_5pct": abs(summary["speed_error"]) <= TARGETS["speed"],
        "limit_cycle_1pct": max(
            summary["cycle_k1_max_after_settle"], summary["cycle_k2_max_after_settle"]
        )
        < TARGETS["cycle"],
        "slip_below_5mm": summary["slip_max"] < TARGETS["slip"],
        "tilt_below_0.01rad": summary["tilt_max"] < TARGETS["tilt"],
        "torso_rms_0.005": rms.get("torso", np.inf) <= TARGETS["torso"],
        "other_y2_rms_0.02": other <= TARGETS["other_y2"],
    }
    return HumanWalkingRecord(summary, t_td, cycle_k1, cycle_k2, slip, tilt)


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else float("nan")


def human_walking_figures(log: RunLog, record: HumanWalkingRecord, folder, window=(2.0, 4.0)):
    """Writes the figures into `folder`: fig5_outputs, phase_portrait, hip_velocity, torques,
    ground_forces, limit_cycle (PNG)."""
    tracking = log.tracking()
    t = log.t
    w = (t >= window[0]) & (t <= window[1])
    tds = record.touchdown_times[
        (record.touchdown_times >= window[0]) & (record.touchdown_times <= window[1])
    ]
    names = ["hip_velocity", *OUTPUT_NAMES]
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 11), sharex=True)
    for ax, name in zip(axes, names, strict=True):
        a, d, _ = tracking[name]
        ax.plot(t[w], d[w], "k--", label="desired")
        ax.plot(t[w], a[w], "C0", label="actual")
        for x in tds:
            ax.axvline(x, color="0.8", lw=0.8)
        ax.set_ylabel(name + (" [m/s]" if name == "hip_velocity" else " [rad]"), fontsize=8)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s] (grey: touchdowns)")
    fig.suptitle("Human-inspired outputs: desired vs actual (cf. the chapter's Fig. 5)")
    save_figure(fig, folder / "fig5_outputs.png")

    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    steady = t >= (
        record.touchdown_times[SETTLE_STEPS] if len(record.touchdown_times) > SETTLE_STEPS else 0
    )
    for ax, j in zip(axes, range(3), strict=True):
        qi, vi = 3 + j, 3 + j  # the left leg's hip, knee, ankle (planar base: q and v alike)
        ax.plot(log.q[steady, qi], log.v[steady, vi], lw=0.6)
        ax.set_xlabel(f"{log.q_names[qi]} [rad]")
        ax.set_ylabel("rate [rad/s]")
    fig.suptitle("Joint phase portraits, left leg, after the first 5 steps (the limit cycle)")
    save_figure(fig, folder / "phase_portrait.png")

    fig, ax = plt.subplots(figsize=(8, 3))
    a, d, _ = tracking["hip_velocity"]
    ax.plot(*decimate(t, a), lw=0.7, label="linearized hip velocity")
    ax.plot(*decimate(t, np.gradient(log.q[:, 0], t)), lw=0.5, alpha=0.6, label="hip x velocity")
    ax.plot(*decimate(t, d), "k--", label="v_hip")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[m/s]")
    ax.legend(fontsize=8)
    save_figure(fig, folder / "hip_velocity.png")

    fig, ax = plt.subplots(figsize=(8, 4))
    for j, name in enumerate(log.u_names):
        ax.plot(t[w], log.u[w, j], lw=0.8, label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.legend(fontsize=7, ncol=3)
    save_figure(fig, folder / "torques.png")

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for k, leg in enumerate(LEGS):
        axes[0].plot(t[w], log.foot_wrench[w, k, 1], lw=0.8, label=f"{leg} F_z")
        axes[1].plot(t[w], log.foot_wrench[w, k, 0], lw=0.8, label=f"{leg} F_x")
    axes[0].set_ylabel("[N]")
    axes[1].set_ylabel("[N]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(fontsize=8)
    save_figure(fig, folder / "ground_forces.png")

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.semilogy(np.arange(1, len(record.cycle_k1) + 1), record.cycle_k1, "o-", label="k vs k+1")
    ax.semilogy(np.arange(1, len(record.cycle_k2) + 1), record.cycle_k2, "s-", label="k vs k+2")
    ax.axhline(TARGETS["cycle"], color="r", ls="--", label="1 %")
    ax.axvline(SETTLE_STEPS + 1, color="0.6", ls=":")
    ax.set_xlabel("touchdown k")
    ax.set_ylabel("|x_k+j - x_k| / |x_k|")
    ax.legend(fontsize=8)
    save_figure(fig, folder / "limit_cycle.png")
