"""What limits the ZMP walkers' push robustness (issue 13), measured on a few pushed walks.

    nice -n 10 .venv/bin/python diagrams/studies/zmp_push_limits.py [CASE ...] [--plot-only]

Each case pushes step 1's single support (t = 1 to 3 s; touchdown at 3 s, then 1 s of double
support) at a phase of it, the sweep's push (`PushConfig`, `!AtTime`, at the torso 0.25 m above
the hip), and walks on to 1.5 s after that single support (the default sweep's end) or a fall
(the sweep's rules: hip below 0.45 m, a contact off the soles, torso pitch beyond 45 deg after
the push). The base scenarios are the shipped diagrams/zmp_walking.yaml (separate LIPM-MPC +
RES-CLF-QP) and diagrams/unified_qp.yaml (eq. 37), with one field changed in the study variants.
`diagrams/studies/zmp_push_5ns.yaml` is the 5 N s case as a scenario for apps/simulate.py.

Per case it prints, from the push on: the COM velocity it added, the LIPM capture point
xi = x + xdot / omega against the stance sole's toe (heel) and the planner's ZMP bound, the
measured CoP (plant's contact wrenches, eq. 21) against the sole's bounds, the ankle torque
against the 30 N m limit, the CLF relaxation, QP and MPC failures, the planned ZMP and the
separate planner's predicted plan, torso pitch and hip height, and how the run ended; and the
capture-point arithmetic (below). Arrays go to results/studies/zmp_push_limits/<case>.npz, the
figure to docs/figures/push_maps/zmp_push_limits.png.

Capture-point arithmetic (LIPM, z0 the robot's COM height): with the ZMP held at the front
bound p of the stance sole for the remaining single support T_r, then at the landed foot's
front bound p + L (L the step length: footholds fixed), the COM is stopped if
xi(t_push) <= p + L exp(-omega T_r). A push of impulse J adds dv = J / m (a short push) to
the COM, so the largest stoppable dv = omega (p + L exp(-omega T_r) - xi_0), xi_0 the unpushed
capture point. p is the sole's toe (0.1524 m ahead of the ankle), the planner's bound (0.135 m)
or the ankle torque limit's: |u_ankle| <= 30 N m caps the CoP at 30 N m / (m g) ahead of the
ankle (less the foot's own weight). Backward the same with the heel (0.0508 m, planner 0.035 m)
and no help from the landing foot (it lands ahead).
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "studies" / "zmp_push_limits"
FIGURE = ROOT / "docs" / "figures" / "push_maps" / "zmp_push_limits.png"
SCENARIOS = {
    "separate": ROOT / "diagrams" / "zmp_walking.yaml",
    "unified": ROOT / "diagrams" / "unified_qp.yaml",
}
T_SS_START, T_SS, T_DS = 1.0, 2.0, 1.0  # step 1's single support (the scenarios' gait)
END = T_SS_START + T_SS + 1.5  # the default sweep's end: 1.5 s after the pushed single support
TORQUE_LIMIT = 30.0
FALL_TORSO = 0.7854  # the sweep's fall_torso_angle [rad]


@dataclasses.dataclass(frozen=True)
class Case:
    controller: str  # "separate" or "unified"
    impulse: float  # [N s], + forward, - backward
    duration: float = 0.05  # [s] (the default sweep's first duration)
    phase: float = 0.2  # fraction of step 1's single support at the push
    w1: float | None = None  # the MPC's ZMP-rate weight (None: the scenario's, 1.0)
    zmp_front: float | None = None  # the gait's front ZMP bound (None: the scenario's 0.135 m)
    zmp_back: float | None = None  # and its back bound (None: the scenario's -0.035 m)
    torque_limit: float | None = None  # the QP's |u| bound (None: the scenario's 30 N m; the
    # model's effort limit is 71.5 N m)

    @property
    def t_push(self) -> float:
        return T_SS_START + self.phase * T_SS


CASES = {
    "sep_f3": Case("separate", 3.0),
    "sep_f5": Case("separate", 5.0),
    "sep_b5": Case("separate", -5.0),
    "sep_f5_long": Case("separate", 5.0, duration=0.2),  # same impulse, 25 N for 0.2 s
    "sep_f5_late": Case("separate", 5.0, phase=0.8),
    "sep_b5_late": Case("separate", -5.0, phase=0.8),
    "sep_f5_w1": Case("separate", 5.0, w1=0.01),  # a ZMP rate 100 times cheaper
    # The plan's front ZMP bound at what the 30 N m ankle gives (30 / (m g) = 0.109 m ahead).
    "sep_f5_front": Case("separate", 5.0, zmp_front=0.10),
    "sep_f7_front": Case("separate", 7.5, zmp_front=0.10),
    # Twice the torque the QP may ask for (60 N m, under the model's 71.5 N m).
    "sep_f5_tau60": Case("separate", 5.0, torque_limit=60.0),
    "sep_b5_tau60": Case("separate", -5.0, torque_limit=60.0),
    "sep_f7_tau60": Case("separate", 7.5, torque_limit=60.0),
    "sep_f5_late_tau60": Case("separate", 5.0, phase=0.8, torque_limit=60.0),
    # The back bound at the sole's heel (0.0508 m behind the ankle; the QP's CoP bound too).
    "sep_b5_heel": Case("separate", -5.0, zmp_back=-0.05),
    "sep_b5_heel_tau60": Case("separate", -5.0, zmp_back=-0.05, torque_limit=60.0),
    "uni_f3": Case("unified", 3.0),
    "uni_f5": Case("unified", 5.0),
    "uni_b5": Case("unified", -5.0),
    "uni_b5_late": Case("unified", -5.0, phase=0.8),
    "uni_f5_front": Case("unified", 5.0, zmp_front=0.10),
    "uni_f5_tau60": Case("unified", 5.0, torque_limit=60.0),
    "uni_b5_tau60": Case("unified", -5.0, torque_limit=60.0),
}


def scenario_of(case: Case):
    from drake_biped.scenario import AtTime, PushConfig, load_scenario, validate

    s = load_scenario(SCENARIOS[case.controller])
    push = PushConfig(
        force=case.impulse / case.duration,
        trigger=AtTime(time=case.t_push),
        duration=case.duration,
        height=s.push.height,
    )
    task = s.task
    if case.zmp_front is not None:
        task = dataclasses.replace(
            task, gait=dataclasses.replace(task.gait, zmp_front=case.zmp_front)
        )
    if case.zmp_back is not None:
        task = dataclasses.replace(
            task, gait=dataclasses.replace(task.gait, zmp_back=case.zmp_back)
        )
    if case.w1 is not None:
        if case.controller == "separate":
            task = dataclasses.replace(task, planner=dataclasses.replace(task.planner, w1=case.w1))
        else:
            task = dataclasses.replace(task, mpc=dataclasses.replace(task.mpc, w1=case.w1))
    controller = s.controller
    if case.torque_limit is not None:
        qp = dataclasses.replace(controller.qp, torque_limit=case.torque_limit)
        controller = dataclasses.replace(controller, qp=qp)
    s = dataclasses.replace(s, push=push, task=task, controller=controller, duration=END)
    return validate(s, "study")


def _advance(simulator, monitor, planner, case: Case) -> tuple[list, list]:
    """Simulates to the end or a fall, keeping the separate planner's plan every re-plan (0.1 s)
    from just before the push."""
    context = simulator.get_mutable_context()
    plans, plan_times = [], []
    t_next = round(case.t_push - 0.1, 6)
    while context.get_time() < END - 1e-9 and monitor.fall is None:
        simulator.AdvanceTo(min(t_next + 0.0005, END))
        if planner is not None:
            own = planner.GetMyContextFromRoot(context)
            plan_times.append(planner.plan_start_time(own))
            plans.append(planner.plan_samples(own))
        t_next += 0.1
    return plans, plan_times


@contextlib.contextmanager
def unified_failures():
    """The unified QP's failed ticks, [(t, why)]: the solver's status, or its own check that the
    predicted ZMP lies inside its bounds (UnifiedQp.solution, wrapped for the run, read only)."""
    from drake_biped.control.unified_qp import UnifiedQp

    failures, solution = [], UnifiedQp.solution

    def recording(self, blocks, result, snap, zmp_state):
        sol = solution(self, blocks, result, snap, zmp_state)
        if not sol.ok:
            failures.append((blocks.t, result.status if not result.ok else "ZMP bound check"))
        return sol

    UnifiedQp.solution = recording
    try:
        yield failures
    finally:
        UnifiedQp.solution = solution


def simulate(name: str, case: Case) -> dict:
    """Runs the case; returns its arrays (saved to OUT/<name>.npz)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_biped.analysis.metrics import measured_zmp
    from drake_biped.analysis.push_compare import MIN_STEP_TIME
    from drake_biped.analysis.records import collect_log, com_trajectory, sole_trajectories
    from drake_biped.diagram import build_diagram
    from drake_biped.run import PushRules, RunMonitor

    scenario = scenario_of(case)
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    rules = PushRules(
        step=1, touchdowns=1, min_step_time=MIN_STEP_TIME, fall_torso_angle=FALL_TORSO
    )
    monitor = RunMonitor(built, END, progress=False, push=rules)
    simulator.set_monitor(monitor)
    planner = built.diagram.GetSubsystemByName("planner") if case.controller == "separate" else None
    with unified_failures() as failures:
        simulator.Initialize()
        plans, plan_times = _advance(simulator, monitor, planner, case)
    statuses = collections.Counter(why for _, why in failures)
    log = collect_log(
        built.loggers, context, built.plant, scenario.model, built.controller.task.tracked
    )
    soles = sole_trajectories(built.plant, log.q)
    cop, in_contact = measured_zmp(log, soles)
    com = com_trajectory(built.plant, log.q)
    names = built.plant.GetPositionNames(add_model_instance_prefix=False)
    mpc = built.diagram.GetSubsystemByName("planner").mpc if planner is not None else None
    data = dict(
        t=log.t,
        com=com,
        com_v=log.extra["com"][:, 2] if "com" in log.extra else np.gradient(com[:, 0], log.t),
        soles=soles,
        cop=cop,
        in_contact=in_contact,
        u=log.u,
        u_names=np.array(log.u_names),
        hip_z=log.q[:, names.index("base_y")],
        torso=log.q[:, names.index("base_qz")],
        delta=log.diagnostic("clf_relaxation"),
        qp_ok=log.diagnostic("qp_ok"),
        at_limit=log.diagnostic("relaxed_at_torque_limit"),
        mode=log.diagnostic("mode"),
        zmp_ref=log.extra["zmp_reference"],
        mpc_failures=log.extra.get("mpc_failures", np.zeros((len(log.t), 1)))[:, 0],
        plans=np.array(plans) if plans else np.zeros((0, 31, 3)),
        plan_times=np.array(plan_times),
        fell=monitor.fall is not None,
        fall_time=monitor.fall["time"] if monitor.fall else math.nan,
        fall_reason=monitor.fall["reason"] if monitor.fall else "",
        qp_statuses=np.array(
            ([f"{k}: {v}" for k, v in sorted(statuses.items())] or ["none"])
            if case.controller == "unified"
            else ["-"]
        ),
        z0=mpc.config.com_height if mpc is not None else float(com[0, 1]),
        mass=built.plant.CalcTotalMass(built.plant.CreateDefaultContext()),
    )
    OUT.mkdir(parents=True, exist_ok=True)
    np.savez(OUT / f"{name}.npz", **data)
    return data


def load(name: str) -> dict:
    with np.load(OUT / f"{name}.npz", allow_pickle=False) as f:
        return {k: (f[k].item() if f[k].ndim == 0 else f[k]) for k in f.files}


# Sole geometry (models/amber3.urdf) and the gait's ZMP bounds, about the ankle [m].
TOE, HEEL = 0.1524, 0.0508
PLAN_FRONT, PLAN_BACK = 0.135, -0.035
STEP = 0.10


def analyse(name: str, case: Case, d: dict) -> dict:
    t = d["t"]
    g = 9.81
    omega = math.sqrt(g / d["z0"])
    k_push = int(np.searchsorted(t, case.t_push))
    k_end_push = int(np.searchsorted(t, case.t_push + case.duration))
    t_td = T_SS_START + T_SS
    k_td = int(np.searchsorted(t, t_td))
    stance = 0 if d["in_contact"][k_push, 0] and not d["in_contact"][k_push, 1] else 1
    ankle = d["soles"][k_push, stance, 0]  # the sole point is below the ankle
    x0, v0 = d["com"][k_push, 0], d["com_v"][k_push]
    xi0 = x0 + v0 / omega
    m = d["mass"]
    dv = case.impulse / m
    v_after = d["com_v"][min(k_end_push + 1, len(t) - 1)]
    T_r = max(t_td - case.t_push, 0.0)
    u = d["u"]
    names = [str(n) for n in d["u_names"]]
    ankle_joints = [i for i, n in enumerate(names) if "ankle" in n]
    # The stance ankle: the one whose leg is the stance leg (names say left/right).
    leg = ("left", "right")[stance]
    stance_ankle = next(i for i in ankle_joints if leg in names[i])
    # Max CoP ahead of the ankle the torque limit allows: |u_ankle| = Fz x lever (foot massless).
    limit = case.torque_limit or TORQUE_LIMIT
    cop_torque_cap = limit / (m * g)

    def stoppable(front: float) -> float:
        if case.impulse >= 0:
            p = ankle + front
            return omega * (p + STEP * math.exp(-omega * T_r) - xi0)
        p = ankle + front  # front is the (negative) heel bound here
        return omega * (xi0 - p)

    if case.impulse >= 0:
        bounds = {"toe": TOE, "planner": PLAN_FRONT, "torque": cop_torque_cap}
    else:
        bounds = {"heel": -HEEL, "planner": PLAN_BACK, "torque": -cop_torque_cap}
    window = slice(k_push, k_td if k_td > k_push else len(t))
    cop_rel = d["cop"][window] - ankle
    bound = TOE if case.impulse >= 0 else -HEEL
    near = np.abs(cop_rel - bound) < 0.01
    u_st = u[window, stance_ankle]
    after = slice(k_push, len(t))
    sat = np.abs(u[after]) > limit - 1e-3
    xi = d["com"][:, 0] + d["com_v"] / omega
    # When the capture point passed for good what the torque-limited ankle can hold (forward)
    # or the heel (backward), and when the MPC first failed and the QP first failed.
    rel = xi[window] - ankle
    beyond = rel > min(cop_torque_cap, TOE) if case.impulse >= 0 else rel < -HEEL
    stays = np.flatnonzero(beyond & np.logical_and.accumulate(beyond[::-1])[::-1])
    t_xi_out = float(t[k_push + stays[0]]) if len(stays) else math.nan
    fails = np.flatnonzero(np.diff(d["mpc_failures"][k_push:]) > 0)
    t_mpc_fail = float(t[k_push + fails[0] + 1]) if len(fails) else math.nan
    qp_fails = np.flatnonzero(d["qp_ok"][k_push:] < 0.5)
    t_qp_fail = float(t[k_push + qp_fails[0]]) if len(qp_fails) else math.nan
    res = dict(
        name=name,
        t_xi_out=t_xi_out,
        t_mpc_fail=t_mpc_fail,
        t_qp_fail=t_qp_fail,
        cop_torque_cap=cop_torque_cap,
        omega=omega,
        dv=dv,
        dv_measured=v_after - v0,
        x0_rel=x0 - ankle,
        v0=v0,
        xi0_rel=xi0 - ankle,
        T_r=T_r,
        stoppable={k: stoppable(b) for k, b in bounds.items()},
        cop_min_rel=float(np.nanmin(cop_rel)),
        cop_max_rel=float(np.nanmax(cop_rel)),
        cop_near_bound=float(np.nanmean(near)),
        ankle_peak=float(np.max(np.abs(u_st))),
        ankle_sat=float(np.mean(np.abs(u_st) > limit - 1e-3)),
        cop_at_sat=float(np.nanmedian(cop_rel[np.abs(u_st) > limit - 1e-3]))
        if np.any(np.abs(u_st) > limit - 1e-3)
        else math.nan,
        hip_td=float(d["hip_z"][min(k_td, len(t) - 1)]),
        limit=limit,
        sat_joints={
            names[j]: float(np.mean(sat[:, j])) for j in range(len(names)) if sat[:, j].any()
        },
        xi_td_rel=float(xi[min(k_td, len(t) - 1)] - ankle) if k_td < len(t) else math.nan,
        delta_max=float(np.max(d["delta"][after])),
        relaxed=float(np.mean(d["delta"][after] > 1e-6)),
        relaxed_at_limit=float(np.mean(d["at_limit"][after])),
        qp_failures=int(np.sum(d["qp_ok"][after] < 0.5)),
        qp_statuses=", ".join(str(x) for x in d["qp_statuses"]) if "qp_statuses" in d else "-",
        mpc_failures=int(d["mpc_failures"][-1] - d["mpc_failures"][k_push]),
        zref_max_rel=float(np.max(d["zmp_ref"][window, 0]) - ankle),
        zref_min_rel=float(np.min(d["zmp_ref"][window, 0]) - ankle),
        torso_peak=float(np.max(np.abs(d["torso"][after]))),
        hip_min=float(np.min(d["hip_z"][after])),
        fell=bool(d["fell"]),
        fall_time=float(d["fall_time"]),
        fall_reason=str(d["fall_reason"]),
        ankle=ankle,
    )
    if len(d["plans"]):
        # The first plan made after the push ended: what the MPC predicts from it.
        i = int(np.searchsorted(d["plan_times"], case.t_push + case.duration))
        i = min(i, len(d["plans"]) - 1)
        X = d["plans"][i]
        res["plan_t"] = float(d["plan_times"][i])
        res["plan_zmp_max_rel"] = float(np.max(X[:, 2]) - ankle)
        res["plan_zmp_min_rel"] = float(np.min(X[:, 2]) - ankle)
        res["plan_com_end_rel"] = float(X[-1, 0] - ankle)
        res["plan_v_end"] = float(X[-1, 1])
        res["plan_xi_end_rel"] = float(X[-1, 0] + X[-1, 1] / omega - ankle)
    return res


def report(r: dict) -> None:
    print(f"\n== {r['name']} ==")
    print(
        f"  push: dv = J/m {r['dv']:+.3f} m/s (COM velocity change measured over the push "
        f"{r['dv_measured']:+.3f}); at the push COM {r['x0_rel'] * 1e3:+.1f} mm from the stance "
        f"ankle, v {r['v0']:+.3f} m/s, xi {r['xi0_rel'] * 1e3:+.1f} mm; omega {r['omega']:.2f} /s, "
        f"single support left T_r {r['T_r']:.2f} s"
    )
    stop = ", ".join(f"{k} {v:.3f}" for k, v in r["stoppable"].items())
    print(f"  stoppable dv (LIPM) with the CoP at the bound [m/s]: {stop}")
    print(
        f"  to touchdown: CoP {r['cop_min_rel'] * 1e3:+.1f} .. {r['cop_max_rel'] * 1e3:+.1f} mm "
        f"from the ankle (toe +152.4, heel -50.8), within 10 mm of the pushed side's bound "
        f"{r['cop_near_bound'] * 100:.0f} % of ticks; planned ZMP "
        f"{r['zref_min_rel'] * 1e3:+.1f} .. "
        f"{r['zref_max_rel'] * 1e3:+.1f} mm; stance ankle torque peak {r['ankle_peak']:.1f} N m, "
        f"at the limit {r['ankle_sat'] * 100:.0f} % of ticks (CoP median then "
        f"{r['cop_at_sat'] * 1e3:+.1f} mm); hip at touchdown {r['hip_td']:.3f} m; xi at touchdown "
        f"{r['xi_td_rel'] * 1e3:+.1f} mm"
    )
    sat = ", ".join(f"{k} {v * 100:.0f} %" for k, v in r["sat_joints"].items()) or "none"
    print(f"  after the push: joints at {r['limit']:g} N m (share of ticks): {sat}")
    print(
        f"  CLF relaxation max {r['delta_max']:.3g} (relaxed {r['relaxed'] * 100:.0f} % of ticks, "
        f"relaxed with a torque at its limit {r['relaxed_at_limit'] * 100:.0f} %), QP failures "
        f"{r['qp_failures']} (unified QP, why: {r['qp_statuses']}), "
        f"MPC failures {r['mpc_failures']}; torso peak {r['torso_peak']:.3f} "
        f"rad, hip min {r['hip_min']:.3f} m"
    )
    if "plan_t" in r:
        print(
            f"  the plan made at {r['plan_t']:.2f} s: ZMP {r['plan_zmp_min_rel'] * 1e3:+.1f} .. "
            f"{r['plan_zmp_max_rel'] * 1e3:+.1f} mm from the stance ankle; at its horizon end COM "
            f"{r['plan_com_end_rel'] * 1e3:+.1f} mm, v {r['plan_v_end']:+.3f} m/s, xi "
            f"{r['plan_xi_end_rel'] * 1e3:+.1f} mm"
        )
    print(
        f"  before touchdown the capture point leaves for good what the stance sole can hold "
        f"(forward: the "
        f"ankle's {r['cop_torque_cap'] * 1e3:.0f} mm or the toe, backward: the heel) at "
        f"{r['t_xi_out']:.3f} s; "
        f"first MPC failure {r['t_mpc_fail']:.2f} s, first QP failure {r['t_qp_fail']:.3f} s"
    )
    end = f"fell at {r['fall_time']:.3f} s: {r['fall_reason']}" if r["fell"] else "survived"
    print(f"  {end}")


FIGURE_CASES = {
    "separate LIPM-MPC + RES-CLF-QP": [
        "sep_f3",
        "sep_f5",
        "sep_b5",
        "sep_f5_tau60",
        "sep_b5_tau60",
    ],
    "unified QP (eq. 37)": ["uni_f3", "uni_f5", "uni_b5", "uni_f5_tau60", "uni_b5_tau60"],
}


def _stance_joint(d: dict, stance: int, joint: str) -> int:
    names = [str(n) for n in d["u_names"]]
    return next(i for i, n in enumerate(names) if joint in n and ("left", "right")[stance] in n)


def figure() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(6, 2, figsize=(13, 15), sharex=True, sharey="row")
    for col, (title, names) in enumerate(FIGURE_CASES.items()):
        ax = axes[:, col]
        ax[0].set_title(title)
        for name in names:
            if not (OUT / f"{name}.npz").exists():
                continue
            case, d = CASES[name], load(name)
            t = d["t"]
            k = int(np.searchsorted(t, case.t_push))
            stance = 0 if d["in_contact"][k, 0] and not d["in_contact"][k, 1] else 1
            ankle = d["soles"][k, stance, 0]
            omega = math.sqrt(9.81 / d["z0"])
            end = f"fell {d['fall_time']:.2f} s" if d["fell"] else "survived"
            label = f"{case.impulse:+g} N s" + (
                f", {case.torque_limit:g} N m" if case.torque_limit else ""
            )
            line = ax[0].plot(t, (d["cop"] - ankle) * 1e3, lw=0.8, label=f"{label}: {end}")[0]
            c = line.get_color()
            ax[0].plot(t, (d["zmp_ref"][:, 0] - ankle) * 1e3, lw=0.8, ls="--", color=c)
            ax[1].plot(t, (d["com"][:, 0] + d["com_v"] / omega - ankle) * 1e3, lw=0.8, color=c)
            ax[2].plot(t, d["u"][:, _stance_joint(d, stance, "ankle")], lw=0.8, color=c)
            ax[3].plot(t, d["u"][:, _stance_joint(d, stance, "knee")], lw=0.8, color=c)
            ax[4].plot(t, d["torso"], lw=0.8, color=c)
            ax[5].plot(t, d["hip_z"], lw=0.8, color=c)
        for a in ax[:2]:
            for y in (TOE, -HEEL):
                a.axhline(y * 1e3, color="k", lw=0.6)
            for y in (PLAN_FRONT, PLAN_BACK):
                a.axhline(y * 1e3, color="k", lw=0.6, ls=":")
            a.axhline((TOE + STEP) * 1e3, color="0.5", lw=0.6)
        for a in ax[2:4]:
            for y in (TORQUE_LIMIT, -TORQUE_LIMIT):
                a.axhline(y, color="k", lw=0.6)
        ax[5].axhline(0.45, color="k", lw=0.6)
        ax[5].set_xlabel("t [s]: push at 1.4 s; touchdown 3 s, double support to 4 s (grey)")
        for a in ax:
            a.axvspan(T_SS_START + T_SS, T_SS_START + T_SS + T_DS, color="0.92", zorder=0)
            a.axvline(1.4, color="r", lw=0.5)
        ax[0].legend(fontsize=7, loc="upper left")
    axes[0, 0].set_ylabel("CoP measured (solid),\nZMP planned (dashed)\n[mm from stance ankle]")
    axes[0, 0].set_ylim(-120, 320)
    axes[1, 0].set_ylabel("capture point x + v/omega\n[mm from stance ankle]")
    axes[1, 0].set_ylim(-300, 450)
    axes[2, 0].set_ylabel("stance ankle torque [N m]\n(limit 30)")
    axes[3, 0].set_ylabel("stance knee torque [N m]")
    axes[4, 0].set_ylabel("torso pitch [rad]")
    axes[5, 0].set_ylabel("hip height [m]")
    axes[0, 0].set_xlim(1.2, END)
    fig.text(
        0.01,
        0.995,
        "sole: toe +152 / heel -51 mm (solid), planner bounds +135 / -35 (dotted), "
        "landing foot's toe +252 (grey)",
        fontsize=8,
        va="top",
    )
    fig.tight_layout(rect=(0, 0, 1, 0.99))
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=100)
    print(f"figure: {FIGURE.relative_to(ROOT)}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", help=f"of {', '.join(CASES)} (default: all)")
    parser.add_argument("--plot-only", action="store_true", help="analyse the saved arrays")
    args = parser.parse_args(argv)
    names = args.cases or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        parser.error(f"unknown cases {unknown}: {list(CASES)}")
    for name in names:
        if not args.plot_only:
            print(f"simulating {name} ...", file=sys.stderr, flush=True)
            simulate(name, CASES[name])
        report(analyse(name, CASES[name], load(name)))
    figure()
    return 0


if __name__ == "__main__":
    sys.exit(main())
