"""apps/reproduce.py and drake_biped/analysis/reproduction.py: the report built from small
recorded outputs (fast), the runner going on past a failed piece, and --quick end to end (slow)."""

import csv
import json
import re
from pathlib import Path

import pytest
from script_modules import load_script

from drake_biped.analysis import reproduction, reproduction_report
from drake_biped.analysis.push_compare import CHAPTER_TABLE2

ROOT = Path(__file__).resolve().parent.parent


def _app():
    return load_script("apps/reproduce.py")


def _write(path: Path, data) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(data if isinstance(data, str) else json.dumps(data))


COMPARE_COLUMNS = (
    "controller,scenario,fell,steps,distance_m,zmp_excursion_max_mm,rms_com_z_mm,rms_torso_mrad,"
    "rms_swing_z_mm,qp_failures,torque_chatter_rms_Nm,torque_chatter_ss_Nm,torque_chatter_ds_Nm,"
    "torque_rate_rms_Nm_per_s,peak_torque_Nm"
).split(",")


def recorded(out: Path, terminal_chatter: float) -> Path:
    """The pieces' outputs, small: the numbers are made up, the files' shapes are the apps'."""
    _write(
        out / "pieces.json",
        {
            "quick": False,
            "commit": "abc1234",
            "finished_utc": "2026-12-21 00:00 UTC",
            "pieces": {
                "table1": {"status": "ok", "seconds": 1.0, "detail": "built", "load": [1, 1]},
                "human_walking": {
                    "status": "failed",
                    "seconds": 2.0,
                    "detail": "exit 3",
                    "load": [1, 2],
                },
            },
        },
    )
    params = {
        "t_ss": 2.0,
        "t_ds": 1.0,
        "mpc_dt": 0.1,
        "mpc_horizon": 3.0,
        "step_length": 0.1,
        "stride_height": 0.04,  # one parameter off the chapter's 5 cm
    }
    _write(
        out / "table1" / "table1.json",
        {"scenarios": {"unified_qp": params}, "total_mass_kg": {"m.urdf": 28.181}},
    )
    rows = []
    for scenario, chatter in (
        ("zmp_walking", 0.27),
        ("unified_qp", 0.2681),
        ("unified_qp_terminal", terminal_chatter),
    ):
        row = dict.fromkeys(COMPARE_COLUMNS, "0.0")
        row.update(controller=scenario, scenario=scenario, fell="False", steps="11/11")
        row.update(distance_m="1.001", torque_chatter_rms_Nm=str(chatter))
        row.update(torque_chatter_ss_Nm="0.08", torque_chatter_ds_Nm="0.06")
        rows.append(row)
        peaks = {"left_ankle_motor": 20.4 + (scenario == "unified_qp_terminal"), "knee": 30}
        _write(
            out / "compare_zmp" / scenario / "summary.json", {"metrics": {"peak_torque_Nm": peaks}}
        )
    with open(out / "compare_zmp" / "comparison.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COMPARE_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    _write(out / "compare_zmp" / "compare_torques.png", "png")
    joints = [{"name": f"j{i}", "type": "revolute", "positions": 1} for i in range(6)]
    _write(
        out / "fig4" / "model.json",
        {
            "model": "m.urdf",
            "links": [f"l{i}" for i in range(7)],
            "joints": joints,
            "actuated_joints": [j["name"] for j in joints],
            "num_positions": 6,
            "num_actuators": 6,
            "coordinates": [f"q{i}" for i in range(6)],
        },
    )
    results, claims = [], []
    for (controller, case), theirs in CHAPTER_TABLE2.items():
        for reading in ("error", "value"):
            scale = 0.5 if reading == "error" else 5.0  # only the error reading is shown
            values = {
                q: scale * v * (4 if case == "push" else 1)
                for q, v in zip(("angular_momentum", "hip_velocity", "torso"), theirs, strict=True)
            }
            results.append(
                {
                    "controller": controller,
                    "case": case,
                    "reading": reading,
                    "window": "pushed_step",
                    **values,
                }
            )
    for name, holds in (("angular_momentum", True), ("hip_velocity", False), ("torso", True)):
        claims.append(
            {
                "claim": f"CLF-K-QP's RMS {name} x",
                "clf_k_qp": 1.0,
                "clf_qp": 2.0,
                "reproduced": holds,
            }
        )
    check = {
        "push": {"steps": [5], "tau_at_start": 0.2115},
        "steps_after_push": 12,
        "fell": {"push": False, "nominal": False},
        "survived_10_steps": True,
    }
    _write(
        out / "push_compare" / "report.json",
        {
            "results": results,
            "claims": {"error/pushed_step": claims},
            "peaks": {
                "CLF-K-QP/push": {"hip_velocity_max": 1.0},
                "CLF-QP/push": {"hip_velocity_max": 1.04},
            },
            "checks": {"CLF-K-QP": check, "CLF-QP": check},
        },
    )
    _write(out / "push_maps" / "summary.md", "| controller | runs |\n|---|---|\n| clf_qp | 3 |\n")
    _write(
        out / "push_maps" / "rows.csv",
        "controller,direction,impulse,phase,survived\n"
        "clf_qp,forward,35.0,0.21,1\nclf_qp,forward,35.0,0.21,0\nclf_k_qp,forward,35.0,0.21,1\n"
        "clf_qp,forward,40.0,0.21,0\n",
    )
    return out


def _summary_row(md: str, title: str) -> str:
    return next(line for line in md.splitlines() if line.startswith(f"| {title}"))


def test_the_report_reads_ours_from_the_outputs_and_judges_by_its_rules(tmp_path):
    md = reproduction_report.build_report(recorded(tmp_path, terminal_chatter=0.5))
    # Table 1: the one parameter off the chapter's makes it partly
    assert "**partly**" in _summary_row(md, "Table 1") and "5 of 6" in _summary_row(md, "Table 1")
    # Fig. 2: 0.5 >= 1.5 x 0.268 in all ticks: chattering, the numbers as recorded
    fig2 = _summary_row(md, "Fig. 2")
    assert "**reproduced**" in fig2 and "0.5 against 0.268 N m" in fig2
    assert "21.4 against 20.4 N m" in fig2  # the ankle's peak from the runs' summary.json
    assert "**not measured**" in _summary_row(md, "Fig. 3")  # no log.npz
    assert "**reproduced**" in _summary_row(md, "Fig. 4")  # 7 links, 6 revolute, no base
    # Table 2: ours (the error reading) beside the chapter's; one ordering of three fails
    assert "25.8 (12.919)" in md and "0.0375 (0.075)" in md
    assert "**partly**" in _summary_row(md, "Table 2") and "2 of 3 hold" in md
    assert "**partly**" in _summary_row(md, "Fig. 6")  # 3 of the 4 findings
    # the chapter's push in the rows (35 N s at 0.21 s): 1 of 2 and 1 of 1, not the 40 N s row
    assert "clf_qp 1 of 2, clf_k_qp 1 of 1" in md
    # the failed piece and its missing output
    assert "| human_walking |" in md and "failed (exit 3)" in md
    assert "Not produced: the outputs of piece `human_walking` (failed)" in md
    assert "| compare_zmp | Figs. 1-3" in md and "not run" in md
    assert "![compare_torques](compare_zmp/compare_torques.png)" in md


def test_no_chattering_when_the_terminal_run_chatters_as_the_other(tmp_path):
    md = reproduction_report.build_report(recorded(tmp_path, terminal_chatter=0.269))
    assert "**not reproduced**" in _summary_row(md, "Fig. 2")


def test_publish_links_an_identical_figure_in_docs_and_copies_a_new_one(tmp_path):
    out = recorded(tmp_path / "out", terminal_chatter=0.5)
    _write(out / "compare_zmp" / "compare_grf.png", "grf")  # (not shown: no log for Fig. 3)
    _write(out / "compare_zmp" / "compare_zmp.png", "zmp, new")
    docs = tmp_path / "docs"
    _write(docs / "figures" / "old_torques.png", "png")  # the same bytes as compare_torques.png
    md = reproduction_report.publish(out, docs).read_text()
    assert "![compare_torques](figures/old_torques.png)" in md
    assert "![compare_zmp](figures/reproduction/compare_zmp/compare_zmp.png)" in md
    assert (docs / "figures" / "reproduction" / "compare_zmp" / "compare_zmp.png").read_text() == (
        "zmp, new"
    )
    assert not (docs / "figures" / "reproduction" / "compare_zmp" / "compare_torques.png").exists()


def test_a_quick_scenario_variant_changes_the_duration_and_the_pushed_step(tmp_path):
    target = reproduction.scenario_variant(
        ROOT / "diagrams" / "push_clf_qp.yaml", tmp_path / "s.yaml", 1.5, push_step=1
    )
    text = target.read_text()
    assert re.search(r"(?m)^duration: 1.5$", text) and "step: 1}" in text
    with pytest.raises(ValueError, match="push trigger"):  # no push in this one
        reproduction.scenario_variant(
            ROOT / "diagrams" / "human_walking.yaml", tmp_path / "h.yaml", 1.0, push_step=1
        )


def test_the_runner_goes_on_past_a_failed_piece_and_exits_1(tmp_path, monkeypatch):
    def broken(folder, quick):
        raise RuntimeError("a bug")

    def fine(folder, quick):
        folder.mkdir(parents=True)
        (folder / "made").write_text(str(quick))

    pieces = (
        reproduction.Piece("first", "one", build=broken),
        reproduction.Piece("second", "two", build=fine),
        reproduction.Piece("app", "three", app_args=lambda folder, quick: ["-c", "exit(4)"]),
    )
    monkeypatch.setattr(reproduction, "PIECES", pieces)
    assert _app().main(["--output", str(tmp_path), "--quick"]) == 1
    assert (tmp_path / "second" / "made").read_text() == "True"
    record = json.loads((tmp_path / "pieces.json").read_text())["pieces"]
    assert record["first"]["status"] == "failed" and "a bug" in record["first"]["detail"]
    assert record["second"]["status"] == "ok"
    assert record["app"] == {**record["app"], "status": "failed", "detail": "exit 4"}
    md = (tmp_path / "reproduction.md").read_text()
    assert "| first | one | failed (RuntimeError: a bug)" in md


@pytest.mark.slow
def test_quick_end_to_end(tmp_path):
    """Every piece on short walks (about a minute on the idle machine)."""
    assert _app().main(["--quick", "--output", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "pieces.json").read_text())
    assert record["quick"] and set(record["pieces"]) == set(reproduction.PIECE_NAMES)
    assert all(p["status"] == "ok" for p in record["pieces"].values())
    md = (tmp_path / "reproduction.md").read_text()
    assert "Not produced" not in md and "not measured" not in md
    for title in ("Table 1", "Fig. 1", "Fig. 2", "Fig. 3", "Fig. 4", "Fig. 5", "Fig. 6", "Table 2"):
        assert re.search(rf"(?m)^## {title}:", md), title
    links = re.findall(r"!\[[^]]*\]\(([^)]+)\)", md)
    assert len(links) >= 10 and all((tmp_path / link).is_file() for link in links)
    table2 = json.loads((tmp_path / "push_compare" / "report.json").read_text())
    ours = next(
        r
        for r in table2["results"]
        if (r["controller"], r["case"], r["reading"], r["window"])
        == ("CLF-QP", "push", "error", "pushed_step")
    )
    assert f"{ours['angular_momentum']:.3g} (24.965)" in md  # read from the piece's report
