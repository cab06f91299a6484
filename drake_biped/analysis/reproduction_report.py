"""reproduction.md: the chapter's figures and tables beside ours, from the pieces' outputs.

For each of the chapter's figures and tables (SECTIONS): what the chapter says (quoted,
CHAPTER_QUOTES) next to ours, read from the outputs reproduction.run_pieces left in OUT/<piece>/
(comparison.csv, the runs' summary.json and log.npz, human_walking.json, report.json,
summary.md, rows.csv; never retyped), the agreement by the rule stated beside it, and the figure
files. A section whose outputs are missing says so and the others are still written. `publish`
writes the same report into docs/ with its figures linked from docs/figures/ (a byte-identical
copy already there) or copied beside it.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
import os
import shutil
from collections.abc import Callable
from pathlib import Path

from drake_biped.analysis import reproduction

# Agreement rules (stated in the report beside each verdict).
CHATTER_RATIO = 1.5  # "chattering": RMS about the 20 ms moving average this many times larger
MAGNITUDE_RATIO = 2.0  # a Table 2 value agrees in magnitude within this factor of the chapter's
ZMP_EXCURSION_MM = 1.0  # "ZMP patterns similar": both inside the support polygon to this


def _fmt(x, digits: int = 3) -> str:
    if x is None or x == "" or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        if x == 0:
            return "0"
        return f"{x:.{digits}g}"
    return str(x)


# What the chapter says, quoted from its text (/work/shared/reference/000_3da62a2a2336bd10.txt).
CHAPTER_QUOTES = {
    "table1": '"For the simulation, the following parameters were implemented (Table 1)": '
    "T_ss 2 s, T_DS 1 s, MPC sampling time 0.1 s, MPC horizon 3 s, step length 10 cm, stride "
    'height 5 cm; the robot: "AMBER 3 ... a human-sized, planar, and fully actuated bipedal '
    'robot with 6 degrees of freedom" (no masses given).',
    "fig1": '"Comparison of ZMP trajectories (left) and joint tracking profiles (right) ... (1) '
    "unified QP with terminal constraints on the COM, (2) unified QP without the terminal "
    'constraints"; "the derived joint trajectories and ZMP patterns (Fig. 1) are similar".',
    "fig2": '"Joint torques ... with (left) and without (right) terminal constraints"; the '
    'terminal constraints "would make the system over-constrained and the control input would '
    'lose continuity and cause chattering as shown in Figs. 2, and 3".',
    "fig3": '"Ground reaction forces ... with (left) and without (right) terminal constraints" '
    "(the same chattering claim as Fig. 2).",
    "fig4": '"Flat footed robot model": theta = [theta_sa, theta_sk, theta_sh, theta_nsh, '
    'theta_nsk, theta_nsa], "the fully-actuated 7-link bipedal robot", D(theta) in R^6x6, '
    "B = I_6 (eq. 47: the stance foot pinned).",
    "fig5": '"Outputs of unperturbed system" (desired and actual human-inspired outputs; no '
    "numbers given).",
    "fig6": '"Torso angle evolution for one perturbed step"; "CLF-K-QP did not immediately drive '
    'the torso angle to its desired trajectory (Fig. 6a)", "performed better in tracking of '
    'angular momentum (Fig. 6b)", "had smaller peak hip velocity and kept the hip velocity '
    'significantly close to the desired hip velocity (Fig. 6c)".',
    "table2": '"F_ext = 700 N horizontally at the torso ... for t = 0.05 s ... when rho(theta) = '
    '0.21"; "RMS values to compare the tracking performance" (Table 2, below; its torso column '
    "has the CLF-K-QP lower, its text says the CLF-K-QP relaxes the torso).",
    "maps": '"the inclusion of centroidal angular momentum regulation in the CLF-QP ... can '
    'robustly reject disturbance due to external perturbations" (one push, no map).',
}


def _read_json(path: Path):
    return json.loads(path.read_text()) if path.is_file() else None


def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _num(value: str):
    if value in ("", None):
        return None
    if value in ("True", "False"):
        return value == "True"
    try:
        return float(value)
    except ValueError:
        return value


def _verdict(n_hold: int, n: int) -> str:
    return "reproduced" if n_hold == n else "not reproduced" if n_hold == 0 else "partly"


@dataclasses.dataclass
class Section:
    title: str  # "Fig. 2: joint torques"
    key: str  # CHAPTER_QUOTES key
    ours: list[str]  # markdown lines
    verdict: str  # reproduced / partly / not reproduced / beyond the chapter
    reason: str  # the measured reason, or the rule
    figures: list[Path]


def _table1(out: Path) -> Section:
    record = json.loads((out / "table1" / "table1.json").read_text())
    chapter = {
        "t_ss": ("T_ss [s]", 2.0),
        "t_ds": ("T_DS [s]", 1.0),
        "mpc_dt": ("MPC sampling time dT [s]", 0.1),
        "mpc_horizon": ("MPC horizon [s]", 3.0),
        "step_length": ("step length [m]", 0.10),
        "stride_height": ("stride height [m]", 0.05),
    }
    names = list(record["scenarios"])
    lines = ["| parameter | chapter | " + " | ".join(f"`{n}.yaml`" for n in names) + " |"]
    lines.append("|---|---|" + "---|" * len(names))
    hold = 0
    for key, (label, theirs) in chapter.items():
        values = [record["scenarios"][n][key] for n in names]
        hold += all(math.isclose(v, theirs, rel_tol=1e-9) for v in values)
        lines.append(f"| {label} | {_fmt(theirs)} | " + " | ".join(_fmt(v) for v in values) + " |")
    masses = ", ".join(
        f"`{Path(m).name}` {_fmt(kg, 4)} kg" for m, kg in record["total_mass_kg"].items()
    )
    lines.append("")
    lines.append(
        f"The models' total masses (README \"AMBER 3 parameters\" has every link's): {masses}. "
        "The chapter gives no model parameters."
    )
    verdict = _verdict(hold, len(chapter))
    reason = f"{hold} of {len(chapter)} parameters equal the chapter's in every ZMP scenario."
    return Section("Table 1: simulation parameters", "table1", lines, verdict, reason, [])


def _compare_rows(out: Path) -> dict[str, dict]:
    rows = _read_csv(out / "compare_zmp" / "comparison.csv")
    return {row["scenario"]: {k: _num(v) for k, v in row.items()} for row in rows}


ZMP_RUNS = (
    ("zmp_walking", "separate MPC + CLF-QP"),
    ("unified_qp", "unified QP"),
    ("unified_qp_terminal", "unified QP, terminal constraints"),
)


def _zmp_table(rows: dict, fields: list[tuple[str, str]]) -> list[str]:
    present = [(s, label) for s, label in ZMP_RUNS if s in rows]
    lines = ["| | " + " | ".join(label for _, label in present) + " |"]
    lines.append("|---|" + "---|" * len(present))
    for column, label in fields:
        digits = 4 if column == "distance_m" else 3  # (1.001 m, not 1)
        cells = " | ".join(_fmt(rows[s].get(column), digits) for s, _ in present)
        lines.append(f"| {label} | {cells} |")
    return lines


def _fig1(out: Path) -> Section:
    rows = _compare_rows(out)
    fields = [
        ("fell", "fell"),
        ("steps", "steps (incl. closing)"),
        ("distance_m", "distance [m]"),
        ("zmp_excursion_max_mm", "ZMP excursion max [mm]"),
        ("rms_com_z_mm", "RMS COM z [mm]"),
        ("rms_torso_mrad", "RMS torso [mrad]"),
        ("rms_swing_z_mm", "RMS swing z [mm]"),
        ("qp_failures", "QP failures"),
    ]
    a, b = rows["unified_qp"], rows["unified_qp_terminal"]
    checks = [
        not a["fell"] and not b["fell"],
        a["steps"] == b["steps"],
        a["zmp_excursion_max_mm"] <= ZMP_EXCURSION_MM
        and b["zmp_excursion_max_mm"] <= ZMP_EXCURSION_MM,
        abs(a["distance_m"] - b["distance_m"]) <= 0.05 * max(abs(a["distance_m"]), 1e-9),
    ]
    reason = (
        f"rule: both unified walks (with and without the terminal constraints) without a fall, "
        f"the same steps, the ZMP inside the support polygon to {ZMP_EXCURSION_MM} mm, distances "
        f"within 5 %: {sum(checks)} of 4 hold (the traces themselves: the figures; no measure of "
        "their difference)."
    )
    figs = [out / "compare_zmp" / n for n in ("compare_zmp.png", "compare_joints.png")]
    return Section(
        "Fig. 1: ZMP trajectories and joint tracking",
        "fig1",
        _zmp_table(rows, fields),
        _verdict(sum(checks), 4),
        reason,
        figs,
    )


def _chatter_verdict(base: float | None, terminal: float | None) -> bool | None:
    if base is None or terminal is None:
        return None
    return terminal >= CHATTER_RATIO * base


def _fig2(out: Path) -> Section:
    rows = _compare_rows(out)
    fields = [
        ("torque_chatter_rms_Nm", "torque chatter, all ticks [N m]"),
        ("torque_chatter_ss_Nm", "torque chatter, single support [N m]"),
        ("torque_chatter_ds_Nm", "torque chatter, double support [N m]"),
        ("torque_rate_rms_Nm_per_s", "RMS du/dt [N m/s]"),
        ("peak_torque_Nm", "peak torque [N m]"),
    ]
    lines = _zmp_table(rows, fields)
    ankle = {}
    for scenario, _ in ZMP_RUNS:
        summary = _read_json(out / "compare_zmp" / scenario / "summary.json")
        if summary is not None:
            peaks = summary["metrics"]["peak_torque_Nm"]
            ankle[scenario] = max(v for k, v in peaks.items() if "ankle" in k)
    if ankle:
        lines.append(
            "| peak ankle torque [N m] (summary.json) | "
            + " | ".join(_fmt(ankle.get(s)) for s, _ in ZMP_RUNS if s in rows)
            + " |"
        )
    a, b = rows["unified_qp"], rows["unified_qp_terminal"]
    found = [
        _chatter_verdict(a[c], b[c])
        for c in ("torque_chatter_rms_Nm", "torque_chatter_ss_Nm", "torque_chatter_ds_Nm")
    ]
    hold = sum(bool(f) for f in found)
    verdict = "reproduced" if found[0] else "partly" if hold else "not reproduced"
    reason = (
        f"rule: chattering if the terminal-constraint run's torque chatter (RMS about the 20 ms "
        f"moving average) is at least {CHATTER_RATIO}x the unified run's: all ticks "
        f"{_fmt(b['torque_chatter_rms_Nm'])} against {_fmt(a['torque_chatter_rms_Nm'])} N m, "
        f"single support {_fmt(b['torque_chatter_ss_Nm'])} against "
        f"{_fmt(a['torque_chatter_ss_Nm'])}, double support {_fmt(b['torque_chatter_ds_Nm'])} "
        f"against {_fmt(a['torque_chatter_ds_Nm'])}."
    )
    if ankle.get("unified_qp_terminal") is not None and ankle.get("unified_qp") is not None:
        reason += (
            " What the terminal constraints change is the plan: the stance ankle's peak "
            f"{_fmt(ankle['unified_qp_terminal'])} against {_fmt(ankle['unified_qp'])} N m "
            '(README "What we observe, against the chapter\'s claims": the double-support '
            "chatter of every controller is the loosely regularized squeeze between the feet)."
        )
    figs = [out / "compare_zmp" / "compare_torques.png"]
    return Section("Fig. 2: joint torques", "fig2", lines, verdict, reason, figs)


def grf_chatter(folder: Path) -> dict | None:
    """RMS of the feet's normal forces about their 20 ms moving average [N] (compare.py's
    torque_chatter_rms on F_z), all ticks and per support phase; None without a log."""
    if not (folder / "log.npz").is_file():
        return None
    from drake_biped.analysis.compare import steady_samples, torque_chatter_rms
    from drake_biped.analysis.records import load_log

    log = load_log(folder / "log.npz")
    t, fz = log.t[1:], log.foot_wrench[1:, :, 1]
    mode = log.diagnostic("mode")[1:]
    steady, single = steady_samples(t, mode), mode != 0
    return {
        "all": torque_chatter_rms(t, fz),
        "ss": torque_chatter_rms(t, fz, where=single & steady),
        "ds": torque_chatter_rms(t, fz, where=~single & steady),
    }


def _fig3(out: Path) -> Section:
    found = {s: grf_chatter(out / "compare_zmp" / s) for s, _ in ZMP_RUNS}
    present = [(s, label) for s, label in ZMP_RUNS if found[s] is not None]
    figs = [out / "compare_zmp" / "compare_grf.png"]
    if not present:
        return Section(
            "Fig. 3: ground reaction forces",
            "fig3",
            ["no run log (log.npz) to measure"],
            "not measured",
            "the runs' logs are missing",
            figs,
        )
    lines = ["| | " + " | ".join(label for _, label in present) + " |"]
    lines.append("|---|" + "---|" * len(present))
    for key, label in (("all", "all ticks"), ("ss", "single support"), ("ds", "double support")):
        cells = " | ".join(_fmt(found[s][key]) for s, _ in present)
        lines.append(f"| normal-force chatter, {label} [N] | {cells} |")
    a, b = found["unified_qp"], found["unified_qp_terminal"]
    if a is None or b is None:
        return Section(
            "Fig. 3: ground reaction forces",
            "fig3",
            lines,
            "not measured",
            "a unified run's log is missing",
            figs,
        )
    checks = [_chatter_verdict(a[k], b[k]) for k in ("all", "ss", "ds")]
    hold = sum(bool(c) for c in checks)
    verdict = "reproduced" if checks[0] else "partly" if hold else "not reproduced"
    reason = (
        f"rule as Fig. 2's, on the feet's normal forces from the runs' log.npz: all ticks "
        f"{_fmt(b['all'])} against {_fmt(a['all'])} N (terminal constraints against none)."
    )
    return Section("Fig. 3: ground reaction forces", "fig3", lines, verdict, reason, figs)


def _fig4(out: Path) -> Section:
    record = json.loads((out / "fig4" / "model.json").read_text())
    revolute = [j for j in record["joints"] if j["type"] == "revolute"]
    lines = [
        f"`{record['model']}`: {len(record['links'])} links ({', '.join(record['links'])}); "
        f"{record['num_actuators']} actuated joints ({', '.join(record['actuated_joints'])}); "
        f"{record['num_positions']} coordinates: {', '.join(record['coordinates'])}.",
    ]
    checks = [len(record["links"]) == 7, record["num_actuators"] == 6, len(revolute) == 6]
    base = [j for j in record["joints"] if j["type"] != "revolute"]
    verdict = _verdict(sum(checks), 3)
    reason = f"rule: 7 links, 6 actuated revolute joints: {sum(checks)} of 3 hold."
    if verdict == "reproduced" and base:
        verdict = "partly"
        reason += (
            f" The coordinates differ: ours add a {base[0]['type']} base joint "
            f"({base[0]['positions']} coordinates) and the ground contact of the simulation "
            "instead of a pinned stance foot, and name the joints by leg (left/right), the "
            "controllers relabelling stance and swing."
        )
    return Section(
        "Fig. 4: the model's coordinates",
        "fig4",
        lines,
        verdict,
        reason,
        [out / "fig4" / "model_coordinates.png"],
    )


def _fig5(out: Path) -> Section:
    record = json.loads((out / "human_walking" / "human_walking.json").read_text())
    rms = record["rms_steady"]
    lines = [
        f"Set B (`diagrams/human_walking.yaml`): {record['steps']} steps, fell "
        f"{_fmt(record['fell'])}, {record['qp_failures']} QP failures, mean hip speed "
        f"{_fmt(record['mean_speed'], 4)} m/s against v_hip {_fmt(record['v_hip'], 4)} "
        f"({_fmt(100 * record['speed_error'])} %), touchdown states k+1 / k+2 "
        f"{_fmt(record['cycle_k1_max_after_settle'], 2)} / "
        f"{_fmt(record['cycle_k2_max_after_settle'], 2)}.",
        "",
        "| output (steady state) | " + " | ".join(rms) + " |",
        "|---|" + "---|" * len(rms),
        "| RMS error (m/s, rad) | " + " | ".join(_fmt(v, 2) for v in rms.values()) + " |",
    ]
    meets = record["meets"]
    hold = sum(bool(v) for v in meets.values())
    failed = [k for k, v in meets.items() if not v]
    reason = (
        f"rule: the walk's done-when targets (human_walking.json `meets`): {hold} of "
        f"{len(meets)} hold" + (f"; not: {', '.join(failed)}" if failed else "") + "."
    )
    figs = [out / "human_walking" / "fig5_outputs.png", out / "push_compare" / "fig5_outputs.png"]
    return Section(
        "Fig. 5: outputs of the unperturbed walk",
        "fig5",
        lines,
        _verdict(hold, len(meets)),
        reason,
        figs,
    )


def _push_report(out: Path) -> dict:
    return json.loads((out / "push_compare" / "report.json").read_text())


def _fig6(out: Path) -> Section:
    report = _push_report(out)
    claims = {c["claim"]: c for c in report["claims"]["error/pushed_step"]}
    lines = [
        "| Fig. 6 | claim (CLF-K-QP against CLF-QP, pushed step) | CLF-K-QP | CLF-QP | holds |"
    ]
    lines.append("|---|---|---|---|---|")
    panel = {"torso": "6a", "angular_momentum": "6b", "hip_velocity": "6c"}
    hold = 0
    for name, c in claims.items():
        key = next(k for k in panel if k in name)
        hold += c["reproduced"]
        lines.append(
            f"| {panel[key]} | {c['claim']} (error RMS) | {_fmt(c['clf_k_qp'])} | "
            f"{_fmt(c['clf_qp'])} | {_fmt(c['reproduced'])} |"
        )
    k_peak = report["peaks"]["CLF-K-QP/push"]["hip_velocity_max"]
    q_peak = report["peaks"]["CLF-QP/push"]["hip_velocity_max"]
    smaller = k_peak < q_peak
    hold += smaller
    lines.append(
        f"| 6c | CLF-K-QP's peak hip velocity smaller [m/s] | {_fmt(k_peak)} | {_fmt(q_peak)} | "
        f"{_fmt(smaller)} |"
    )
    n = len(claims) + 1
    reason = f"rule: the chapter's findings under the push, as measured: {hold} of {n} hold."
    hip = next((c for name, c in claims.items() if "hip_velocity" in name), None)
    if hip is not None:
        from drake_biped.analysis.push_compare import CHAPTER_TABLE2

        table = CHAPTER_TABLE2
        theirs = 1 - table[("CLF-K-QP", "push")][1] / table[("CLF-QP", "push")][1]
        ours = 1 - hip["clf_k_qp"] / hip["clf_qp"]
        reason += (
            f" The CLF-K-QP's hip-velocity RMS is {_fmt(100 * ours, 2)} % below the CLF-QP's "
            f"(the chapter's Table 2: {_fmt(100 * theirs, 2)} %); "
            'README "Push recovery (Table 2)": the impulse decides the hip velocity and the '
            "sole's CoP bound binds for most of the pushed step in both controllers."
        )
    return Section(
        "Fig. 6: the perturbed step",
        "fig6",
        lines,
        _verdict(hold, n),
        reason,
        [out / "push_compare" / "fig6_push.png"],
    )


def _table2(out: Path) -> Section:
    from drake_biped.analysis.push_compare import (
        CASES,
        CHAPTER_TABLE2,
        CHOSEN,
        CONTROLLERS,
        QUANTITIES,
        UNITS,
    )

    report = _push_report(out)
    reading, win = CHOSEN
    ours = {
        (r["controller"], r["case"]): r
        for r in report["results"]
        if r["reading"] == reading and r["window"] == win
    }
    head = [f"{c} {q.replace('_', ' ')} [{UNITS[q]}]" for c in CONTROLLERS for q in QUANTITIES]
    lines = ["| RMS, ours (chapter's) | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
    ratios = []
    for case in CASES:
        cells = []
        for c in CONTROLLERS:
            for j, q in enumerate(QUANTITIES):
                theirs = CHAPTER_TABLE2[(c, case)][j]
                value = ours[(c, case)][q]
                ratios.append(value / theirs)
                cells.append(f"{_fmt(value)} ({theirs:.3f})")
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    claims = report["claims"][f"{reading}/{win}"]
    ordered = sum(c["reproduced"] for c in claims)
    pushed_larger = sum(
        ours[(c, "push")][q] > ours[(c, "nominal")][q] for c in CONTROLLERS for q in QUANTITIES
    )
    in_magnitude = sum(1 / MAGNITUDE_RATIO <= r <= MAGNITUDE_RATIO for r in ratios)
    checks = report["checks"]
    survived = [c for c, ch in checks.items() if ch["survived_10_steps"]]
    lines += [
        "",
        f'Our reading: the RMS of the {reading} over the window `{win}` (README "Push recovery '
        '(Table 2)"; `table2.md` has the other readings). Push as triggered: '
        + ", ".join(
            f"{c} step {ch['push']['steps']} from tau {_fmt(ch['push']['tau_at_start'], 4)} s, "
            f"{ch['steps_after_push']} steps after it, fell {_fmt(any(ch['fell'].values()))}"
            for c, ch in checks.items()
        )
        + ".",
        "",
        f"Ours over the chapter's, per cell: {_fmt(min(ratios), 2)} to {_fmt(max(ratios), 2)}.",
    ]
    n_cells = len(ratios)
    reason = (
        f"rule: the chapter's orderings (CLF-K-QP lower momentum and hip velocity, higher torso, "
        f"as its text says: {ordered} of {len(claims)} hold; pushed above nominal in "
        f"{pushed_larger} of {n_cells // 2} cells) and magnitudes (within {MAGNITUDE_RATIO}x of "
        f"the chapter's: {in_magnitude} of {n_cells} cells); {len(survived)} of "
        f"{len(checks)} controllers walked 10 steps after the push."
    )
    all_ordered = ordered == len(claims) and pushed_larger == n_cells // 2
    if all_ordered and in_magnitude == n_cells:
        verdict = "reproduced"
    elif ordered or pushed_larger or in_magnitude:
        verdict = "partly"
    else:
        verdict = "not reproduced"
    if in_magnitude < n_cells:
        reason += (
            ' The README ("Push recovery (Table 2)", Magnitudes) gives why the magnitudes '
            "differ as far as measured: the chapter's model (stance foot pinned, no CoP limit, "
            "its own gait) is not ours; what makes its nominal momentum RMS as large as 3.5 N m s "
            "was not found."
        )
    figs = [out / "push_compare" / "fig5_outputs.png", out / "push_compare" / "fig6_push.png"]
    return Section(
        "Table 2: controller comparison under the push", "table2", lines, verdict, reason, figs
    )


def _maps(out: Path) -> Section:
    from drake_biped.analysis.sweep import load_sweep

    folder = out / "push_maps"
    summary = (folder / "summary.md").read_text().strip().splitlines()
    chapter = load_sweep(reproduction.SWEEP).chapter_push
    rows = _read_csv(folder / "rows.csv")
    lines = [*summary, ""]
    counts = []
    for controller in ("clf_qp", "clf_k_qp"):
        at = [
            r
            for r in rows
            if r["controller"] == controller
            and r["direction"] == "forward"
            and math.isclose(float(r["impulse"]), chapter.impulse)
            and math.isclose(float(r["phase"]), chapter.phase)
        ]
        kept = sum(r["survived"] in ("1", "True") for r in at)
        counts.append(f"{controller} {kept} of {len(at)}")
    lines.append(
        f"The chapter's push ({_fmt(chapter.impulse)} N s forward at rho = "
        f"{_fmt(chapter.phase)} s, both durations and pushed steps) in the rows: survived by "
        + ", ".join(counts)
        + "."
    )
    figs = [folder / "boundaries.png"] + sorted(folder.glob("map_*.png"))
    reason = (
        "the chapter shows one push; the maps are ours, redrawn from the committed rows of the "
        "default sweep (`docs/figures/push_maps/default/rows.csv`, not re-run)."
    )
    return Section(
        "Beyond the chapter: push-robustness maps",
        "maps",
        lines,
        "beyond the chapter",
        reason,
        figs,
    )


SECTIONS = (
    ("table1", _table1),
    ("compare_zmp", _fig1),
    ("compare_zmp", _fig2),
    ("compare_zmp", _fig3),
    ("fig4", _fig4),
    ("human_walking", _fig5),
    ("push_compare", _fig6),
    ("push_compare", _table2),
    ("push_maps", _maps),
)


def _relative(path: Path, base: Path) -> str:
    return os.path.relpath(path, base)


def build_report(out: Path, link: Callable[[Path], str] | None = None) -> str:
    """reproduction.md's text from the pieces' outputs in `out`; `link` maps a figure file to
    its link (default: relative to `out`). A section whose outputs are missing says so."""
    out = Path(out)
    link = link or (lambda p: _relative(p, out))
    record = _read_json(out / "pieces.json") or {"pieces": {}}
    pieces = record["pieces"]
    quick = any(p.get("quick", record.get("quick")) for p in pieces.values())
    # the commit of each piece's run (--only runs one piece again, maybe on a later commit)
    top = record.get("commit", "unknown")
    commits = ", ".join(sorted({p.get("commit", top) for p in pieces.values()})) or "none"
    lines = [
        "# The chapter's figures and tables, reproduced",
        "",
        "Written by `python apps/reproduce.py` (drake_biped/analysis/reproduction.py) from the "
        'outputs of the apps it ran; every number of "ours" is read from those outputs. '
        f"Commits {commits} (each piece's below), finished {record.get('finished_utc', '?')} "
        f"on {record.get('cpus', '?')} CPUs (wall times depend on the load: the 1-minute average)"
        f"{'; **--quick: short walks, the verdicts are of those**' if quick else ''}.",
        "",
        "| piece | makes | status | commit | wall time [s] | CPU time [s] | load at start, end |",
        "|---|---|---|---|---|---|---|",
    ]
    for piece in reproduction.PIECES:  # (looked up here: a test swaps them)
        p = pieces.get(piece.name)
        if p is None:
            lines.append(f"| {piece.name} | {piece.makes} | not run | | | | |")
        else:
            load = ", ".join(f"{x:.1f}" for x in p["load"])
            status = p["status"] + ("" if p["status"] == "ok" else f" ({p['detail']})")
            cpu = _fmt(p.get("cpu_seconds"))
            lines.append(
                f"| {piece.name} | {piece.makes} | {status} | {p.get('commit', top)} | "
                f"{p['seconds']:.0f} | {cpu} | {load} |"
            )
    summary = ["", "| chapter | agreement | why |", "|---|---|---|"]
    body = []
    for piece_name, make in SECTIONS:
        try:
            section = make(out)
        except (FileNotFoundError, KeyError, ValueError, TypeError) as e:
            status = pieces.get(piece_name, {}).get("status", "not run")
            title = make.__name__.strip("_")
            body += [
                f"## {title}",
                "",
                f"Not produced: the outputs of piece `{piece_name}` ({status}) are missing or "
                f"incomplete ({type(e).__name__}: {e}).",
                "",
            ]
            summary.append(f"| {title} | not produced | piece `{piece_name}`: {status} |")
            continue
        summary.append(f"| {section.title} | **{section.verdict}** | {section.reason} |")
        body += [f"## {section.title}", "", f"**Chapter**: {CHAPTER_QUOTES[section.key]}", ""]
        body += ["**Ours**:", "", *section.ours, ""]
        body += [f"**Agreement: {section.verdict}**. {section.reason}", ""]
        shown = [f for f in section.figures if f.is_file()]
        if shown:
            body += [f"![{f.stem}]({link(f)})" for f in shown] + [""]
        missing = [f.name for f in section.figures if not f.is_file()]
        if missing:
            body += [f"(figures not made: {', '.join(missing)})", ""]
    return "\n".join(lines + summary + [""] + body)


def write_report(out: Path) -> Path:
    path = Path(out) / "reproduction.md"
    path.write_text(build_report(out))
    return path


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def publish(out: Path, docs: Path) -> Path:
    """docs/reproduction.md: the report with each figure linked to a byte-identical file under
    docs/figures/ when there is one, else to its copy in docs/figures/reproduction/<piece>/."""
    out, docs = Path(out), Path(docs)
    figures = docs / "figures"
    known = {_digest(p): p for p in sorted(figures.rglob("*.png"))} if figures.is_dir() else {}

    def link(path: Path) -> str:
        same = known.get(_digest(path))
        if same is None:
            same = figures / "reproduction" / path.relative_to(out)
            same.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, same)
            known[_digest(same)] = same
        return _relative(same, docs)

    target = docs / "reproduction.md"
    target.write_text(build_report(out, link))
    return target
