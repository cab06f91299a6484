"""The chapter's push comparison (Simulation Result, Table 2, Figs. 5-6) from run records.

Two controllers (the human-inspired CLF-QP and the CLF-K-QP of eqs. 55-61), each walked
nominal and pushed (the same scenario with its push removed: the same gait, gains, start).
Table 2 is the RMS of three quantities over a window of each run:

- angular momentum: the centroidal angular momentum k about the COM (eqs. 38-46) [N m s]
  against its desired value R, the momentum of the ideal state on the PHZD surface at the
  current phase (eq. 46 at it: the chapter's "Unification" section). Both as the controller
  reported them (its `centroidal_momentum` and `desired_momentum` ports, logged for the CLF-QP
  as well as the CLF-K-QP); a log without them gets both from
  control/angular_momentum.CentroidalMomentum of the logged state and `ideal_state`;
- hip velocity: the linearized hip velocity over the stance ankle, y1^a of eq. (50), against
  v_hip [m/s];
- torso angle: the torso's pitch, y2^a's torso row, against its CWF target [rad].

The chapter says neither which quantity's RMS (the error from the desired value or the value
itself) nor over which window. Both readings are computed (READINGS):

- "error" (our choice): the RMS of actual - desired. The chapter compares "the tracking
  performance" with RMS values, and the value reading cannot give its hip velocity: the hip
  walks at v_hip ~ 0.5 m/s, an RMS of 0.064 m/s can only be a deviation.
- "value": the RMS of the actual value.

and over three windows (WINDOWS), each defined by step and phase, not clock time (the pushed
step ends early, and the two controllers' steps differ in length); the nominal run's window is
the same step (and phase) of the unpushed walk:

- "pushed_step" (our choice): the whole pushed step, from the touchdown that starts it to the
  one that ends it: the chapter's Fig. 6 is "for one perturbed step". It holds the impact at
  the step's start, which the nominal row then measures too.
- "push_to_touchdown": from the push (the tick after the phase reaches the trigger's tau on
  the pushed step: where the injector starts it) to the touchdown that ends the step.
- "steps_N_to_N+2": the pushed step and the two after it, whole (the push's effect on the hip
  velocity lasts into the next step).
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from drake_biped.analysis.records import RunLog
from drake_biped.control.angular_momentum import CentroidalMomentum
from drake_biped.control.robot_model import RobotModel
from drake_biped.tasks.human_walking import WALKING_STATE

# A rise of the task's step count this soon after the previous one is no step [s]. Made for the
# touchdown detection firing on ticks in a row under hard pushes; since ded096c the task's
# lift-off guard stops that at the source, and the rule stays so that step counts compare with
# the runs made before (it would also drop a recovery step quicker than this). One rule for the
# comparison, the bisection and the sweeps.
MIN_STEP_TIME = 0.2

CONTROLLERS = ("CLF-K-QP", "CLF-QP")
CASES = ("push", "nominal")
QUANTITIES = ("angular_momentum", "hip_velocity", "torso")
UNITS = {"angular_momentum": "N m s", "hip_velocity": "m/s", "torso": "rad"}
READINGS = ("error", "value")
# name -> (from the push, not the step's start; steps after the pushed one in the window)
WINDOWS = {"pushed_step": (False, 0), "push_to_touchdown": (True, 0), "steps_N_to_N+2": (False, 2)}
CHOSEN = ("error", "pushed_step")  # our reading of Table 2
# The chapter's Table 2: (controller, case) -> RMS of (angular momentum, hip velocity, torso).
CHAPTER_TABLE2 = {
    ("CLF-K-QP", "push"): (12.919, 0.289, 0.008),
    ("CLF-K-QP", "nominal"): (3.496, 0.064, 0.004),
    ("CLF-QP", "push"): (24.965, 0.380, 0.021),
    ("CLF-QP", "nominal"): (5.225, 0.075, 0.005),
}


@dataclasses.dataclass
class PushSignals:
    """A run's signals of Table 2 and Fig. 6, per logged tick."""

    t: np.ndarray
    steps: np.ndarray  # the task's step count (touchdowns since the start)
    tau: np.ndarray  # the task's phase [s]
    push_force: np.ndarray  # [N] (zeros for an unpushed run)
    actual: dict[str, np.ndarray]  # QUANTITIES -> actual value
    desired: dict[str, np.ndarray]  # QUANTITIES -> desired value

    def touchdown_times(self) -> np.ndarray:
        """The ticks where the step count rises [s]."""
        return self.t[1:][np.diff(self.steps) > 0]


def centroidal_momenta(robot: RobotModel, states: np.ndarray) -> np.ndarray:
    """k about the COM (+y) of each state (T, nx) [N m s] (CentroidalMomentum, eqs. 38-46)."""
    momentum = CentroidalMomentum(robot)
    return np.array([momentum.evaluate(x)[0] for x in states])


def push_signals(log: RunLog) -> PushSignals:
    """The signals of a human-inspired run's log (its output_tracking, walking_state,
    push_force, and k and R: the controller's, else computed from the logged and the ideal
    states)."""
    tracking = log.tracking()
    if tracking is None or "walking_state" not in log.extra or "ideal_state" not in log.extra:
        raise ValueError("not a human-inspired walk's log (no output_tracking / walking_state)")
    walking = log.extra["walking_state"]
    x = np.hstack([log.q, log.v])
    hip, hip_d, _ = tracking["hip_velocity"]
    torso, torso_d, _ = tracking["torso"]
    push = log.extra.get("push_force")
    if "centroidal_momentum" in log.extra and "desired_momentum" in log.extra:
        k, R = log.extra["centroidal_momentum"][:, 0], log.extra["desired_momentum"][:, 0]
    else:
        robot = RobotModel(log.model_file)
        k, R = centroidal_momenta(robot, x), centroidal_momenta(robot, log.extra["ideal_state"])
    return PushSignals(
        t=log.t,
        steps=np.rint(walking[:, WALKING_STATE.index("steps")]).astype(int),
        tau=walking[:, WALKING_STATE.index("tau")],
        push_force=np.zeros(len(log.t)) if push is None else push[:, 0],
        actual={
            "angular_momentum": k,
            "hip_velocity": hip,
            "torso": torso,
        },
        desired={
            "angular_momentum": R,
            "hip_velocity": hip_d,
            "torso": torso_d,
        },
    )


def window(
    signals: PushSignals, step: int, tau: float, steps_after: int, from_push: bool = True
) -> tuple[int, int]:
    """Tick indices [start, end) of a window: from the tick after the phase first reaches
    `tau` on step `step` (where the push injector's phase trigger starts the push), or with
    `from_push` False from the step's first tick, to the touchdown that ends step
    `step + steps_after` (or the log's end)."""
    on_step = signals.steps == step
    reached = np.flatnonzero(on_step & (signals.tau >= tau))
    if len(reached) == 0:
        raise ValueError(f"the run never reaches tau = {tau} on step {step}")
    start = int(reached[0]) + 1 if from_push else int(np.flatnonzero(on_step)[0])
    later = np.flatnonzero(signals.steps > step + steps_after)
    end = int(later[0]) if len(later) else len(signals.t)
    return start, end


def rms_table(
    signals: PushSignals, step: int, tau: float, reading: str, win: str
) -> dict[str, float]:
    """RMS of each quantity over the window `win` (WINDOWS) of the push on `step` at `tau`,
    of the error (actual - desired) or of the value (`reading`, READINGS)."""
    if reading not in READINGS or win not in WINDOWS:
        raise ValueError(f"reading, window must be in {READINGS}, {tuple(WINDOWS)}")
    from_push, steps_after = WINDOWS[win]
    start, end = window(signals, step, tau, steps_after, from_push)
    rms = {}
    for name in QUANTITIES:
        a = signals.actual[name][start:end]
        y = a - signals.desired[name][start:end] if reading == "error" else a
        rms[name] = float(np.sqrt(np.mean(y * y)))
    return rms


def pushed_step_check(signals: PushSignals, step: int, tau: float, duration: float) -> dict:
    """Where the logged push acted: its ticks, the steps it acted on, the phase at its start,
    and whether that is the trigger's (one push, its whole duration, on `step` from `tau`)."""
    pushing = np.flatnonzero(signals.push_force != 0.0)
    if len(pushing) == 0:
        return {"pushed": False}
    dt = float(np.median(np.diff(signals.t)))
    first = int(pushing[0])
    runs = 1 + int(np.count_nonzero(np.diff(pushing) > 1))
    start, _ = window(signals, step, tau, 0)
    return {
        "pushed": True,
        "start_time": float(signals.t[first]),
        "ticks": len(pushing),
        "pushes": runs,
        "steps": sorted({int(s) for s in signals.steps[pushing]}),
        "tau_at_start": float(signals.tau[first]),
        "as_triggered": bool(
            runs == 1
            and first == start
            and abs(len(pushing) - duration / dt) <= 1
            and set(signals.steps[pushing]) == {step}
        ),
    }


def steps_after_push(signals: PushSignals, step: int, min_step_time: float = MIN_STEP_TIME) -> int:
    """Steps walked after the pushed one: touchdowns after the one ending the pushed step,
    each at least `min_step_time` [s] after the previous touchdown (a detection firing on
    ticks in a row is no step; analysis/push_bisection.py counts alike)."""
    ticks = np.flatnonzero(np.diff(signals.steps) > 0) + 1
    times = signals.t[ticks]
    apart = np.diff(times, prepend=-np.inf) >= min_step_time
    after = signals.steps[ticks] > step + 1
    return int(np.count_nonzero(apart & after))


def saturation(
    log: RunLog,
    signals: PushSignals,
    step: int,
    tau: float,
    win: str,
    bounds: tuple[float, float],
    tol: float = 0.002,
) -> dict:
    """How much of the window the controller had no authority left: the fraction of its ticks
    with the stance sole's CoP (-M_y / F_z of the measured wrench, about the sole point) within
    `tol` [m] of, or beyond, the QP's sole-ZMP bounds `bounds` = (back, front) [m], with the
    tracking CLF relaxed (delta_1 > 0, eq. 33), and with the momentum CLF relaxed (delta_2 > 0,
    the CLF-K-QP's momentum_clf port; NaN without it)."""
    from drake_biped.control.controller_io import RELAXED

    from_push, steps_after = WINDOWS[win]
    start, end = window(signals, step, tau, steps_after, from_push)
    ticks = np.arange(start, end)
    stance = np.rint(log.extra["walking_state"][ticks, WALKING_STATE.index("stance")])
    wrench = log.foot_wrench[ticks, stance.astype(int)]
    cop = -wrench[:, 2] / np.maximum(wrench[:, 1], 1e-9)
    back, front = bounds
    on_bound = (cop <= back + tol) | (cop >= front - tol)
    relaxed = log.diagnostic("clf_relaxation")[ticks] > RELAXED
    momentum = log.extra.get("momentum_clf")
    k_relaxed = np.nan if momentum is None else float(np.mean(momentum[ticks, 1] > RELAXED))
    return {
        "cop_on_bound": float(np.mean(on_bound)),
        "clf_relaxed": float(np.mean(relaxed)),
        "momentum_clf_relaxed": k_relaxed,
    }


def peaks(signals: PushSignals, step: int, tau: float) -> dict:
    """Over the pushed step from the push: the largest hip velocity [m/s], |torso error|
    [rad] and |k - R| [N m s], and how long the pushed step lasted [s]."""
    start, end = window(signals, step, tau, 0)
    whole, _ = window(signals, step, tau, 0, from_push=False)
    err = {n: np.abs(signals.actual[n] - signals.desired[n])[start:end] for n in QUANTITIES}
    return {
        "hip_velocity_max": float(signals.actual["hip_velocity"][start:end].max()),
        "torso_error_max": float(err["torso"].max()),
        "momentum_error_max": float(err["angular_momentum"].max()),
        "step_duration": float(signals.t[min(end, len(signals.t) - 1)] - signals.t[whole]),
    }


def table_rows(results: dict, chapter=CHAPTER_TABLE2) -> list[dict]:
    """CSV rows: one per (reading, window, controller, case) with ours and the chapter's.

    `results`: (controller, case, reading, window) -> {quantity: RMS}."""
    rows = []
    for (controller, case, reading, win), rms in sorted(results.items()):
        theirs = chapter.get((controller, case))
        row = {"reading": reading, "window": win, "controller": controller, "case": case}
        for j, name in enumerate(QUANTITIES):
            row[name] = rms[name]
            row[f"chapter_{name}"] = theirs[j] if theirs else float("nan")
        rows.append(row)
    return rows


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def markdown_table(results: dict, reading: str, win: str, chapter=CHAPTER_TABLE2) -> str:
    """Table 2 laid out as the chapter's (controllers side by side, push and nominal rows),
    ours beside the chapter's in each cell: "ours (chapter)"."""
    head = ["RMS"] + [
        f"{c} {name.replace('_', ' ')} [{UNITS[name]}]" for c in CONTROLLERS for name in QUANTITIES
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for case in CASES:
        cells = [case]
        for controller in CONTROLLERS:
            rms = results.get((controller, case, reading, win))
            theirs = chapter[(controller, case)]
            for j, name in enumerate(QUANTITIES):
                ours = "n/a" if rms is None else f"{rms[name]:.3g}"
                cells.append(f"{ours} ({theirs[j]:.3f})")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def claims(results: dict, reading: str, win: str) -> list[dict]:
    """The chapter's three findings under the push, as measured: CLF-K-QP has the lower RMS
    angular momentum and hip velocity, and the higher RMS torso angle, than CLF-QP."""
    k = results.get(("CLF-K-QP", "push", reading, win))
    q = results.get(("CLF-QP", "push", reading, win))
    if k is None or q is None:
        return []
    wanted = {"angular_momentum": "lower", "hip_velocity": "lower", "torso": "higher"}
    found = []
    for name, direction in wanted.items():
        holds = k[name] < q[name] if direction == "lower" else k[name] > q[name]
        found.append(
            {
                "claim": f"CLF-K-QP's RMS {name} {direction} than CLF-QP's",
                "clf_k_qp": k[name],
                "clf_qp": q[name],
                "reproduced": bool(holds),
            }
        )
    return found


@dataclasses.dataclass
class PushRun:
    """One controller's pushed and nominal runs: their signals and summaries."""

    controller: str
    step: int  # the pushed step (the trigger's)
    tau: float  # the trigger's phase [s]
    duration: float  # the push's [s]
    signals: dict[str, PushSignals]  # case -> signals
    summaries: dict[str, dict]  # case -> the run's summary.json


def nominal_twin(scenario):
    """The pushed scenario without its push (the same walk otherwise), named <name>_nominal."""
    from drake_biped.scenario import PushConfig

    return dataclasses.replace(scenario, name=f"{scenario.name}_nominal", push=PushConfig())


def push_trigger(scenario) -> tuple[int, float]:
    """(step, tau) of a scenario's phase-triggered push on a chosen step."""
    trigger = scenario.push.trigger
    if getattr(trigger, "step", None) is None or not hasattr(trigger, "tau"):
        raise ValueError(f"{scenario.name}: push.trigger must be !AtPhase with a step")
    return int(trigger.step), float(trigger.tau)


def measure(runs: list[PushRun]) -> dict:
    """(controller, case, reading, window) -> {quantity: RMS} of every run."""
    results = {}
    for run in runs:
        for case, signals in run.signals.items():
            for reading in READINGS:
                for win in WINDOWS:
                    rms = rms_table(signals, run.step, run.tau, reading, win)
                    results[(run.controller, case, reading, win)] = rms
    return results


def run_checks(run: PushRun) -> dict:
    """The done-when of a pushed run: the push as triggered, no fall, >= 10 steps after it, and
    QP failures (held and counted by the controller)."""
    pushed = run.signals["push"]
    summary = run.summaries["push"]
    after = steps_after_push(pushed, run.step)
    check = pushed_step_check(pushed, run.step, run.tau, run.duration)
    return {
        "push": check,
        "fell": {case: bool(s.get("fell")) for case, s in run.summaries.items()},
        "qp_failures": {case: s.get("qp_failures") for case, s in run.summaries.items()},
        "steps_after_push": after,
        "nominal_steps": int(run.signals["nominal"].steps[-1]),
        "survived_10_steps": bool(not summary.get("fell") and after >= 10),
    }


def load_or_run(scenario, folder: Path, reuse: bool):
    """(log, summary) of a scenario's record in `folder`: read when `reuse`, else simulated
    (drake_biped.run.run_scenario, which writes it)."""
    import json

    from drake_biped.analysis.records import load_log

    if reuse:
        summary = json.loads((folder / "summary.json").read_text())
        return load_log(folder / "log.npz"), summary
    from drake_biped.run import run_scenario

    result = run_scenario(scenario, folder, save_figures=False)
    return result.log, result.summary


def compare_push_controllers(scenarios: dict, output: Path, reuse: bool = False) -> dict:
    """Runs (or reads, `reuse`) each controller's pushed scenario and its nominal twin into
    output/<scenario name>/, and writes output/table2.md, table2.csv, report.json,
    fig5_outputs.png and fig6_push.png. `scenarios`: controller (CONTROLLERS) -> its pushed
    Scenario. Returns the report (the checks, the results, the claims)."""
    import json

    from drake_biped.analysis.push_compare_figures import fig5_outputs, fig6_push

    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    from drake_biped.analysis.judge import run_geometry

    runs, nominal_logs, saturated = [], {}, {}
    for controller, scenario in scenarios.items():
        step, tau = push_trigger(scenario)
        support = run_geometry(scenario).support
        margin = scenario.task.zmp_margin
        bounds = (-support.heel + margin, support.toe - margin)
        signals, summaries = {}, {}
        for case, sc in (("push", scenario), ("nominal", nominal_twin(scenario))):
            log, summary = load_or_run(sc, output / sc.name, reuse)
            signals[case], summaries[case] = push_signals(log), summary
            if case == "nominal":
                nominal_logs[controller] = log
            for win in ("pushed_step", "push_to_touchdown"):
                found = saturation(log, signals[case], step, tau, win, bounds)
                saturated[f"{controller}/{case}/{win}"] = found
        runs.append(PushRun(controller, step, tau, scenario.push.duration, signals, summaries))
    results = measure(runs)
    rows = table_rows(results)
    write_csv(rows, output / "table2.csv")
    sections = []
    for reading in READINGS:
        for win in WINDOWS:
            mark = " (our reading)" if (reading, win) == CHOSEN else ""
            sections.append(f"### {reading}, window {win}{mark}\n\n")
            sections.append(markdown_table(results, reading, win) + "\n\n")
    (output / "table2.md").write_text("# Table 2: RMS, ours (chapter's)\n\n" + "".join(sections))
    fig5_outputs(nominal_logs, runs, output / "fig5_outputs.png")
    fig6_push(runs, output / "fig6_push.png")
    report = {
        "checks": {run.controller: run_checks(run) for run in runs},
        "claims": {f"{r}/{w}": claims(results, r, w) for r in READINGS for w in WINDOWS},
        "saturation": saturated,
        "peaks": {
            f"{run.controller}/{case}": peaks(sig, run.step, run.tau)
            for run in runs
            for case, sig in run.signals.items()
        },
        "results": [
            {"controller": c, "case": k, "reading": r, "window": w, **rms}
            for (c, k, r, w), rms in sorted(results.items())
        ],
    }
    (output / "report.json").write_text(json.dumps(report, indent=1))
    return report
