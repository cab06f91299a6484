import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from script_modules import load_script

from drake_biped.analysis.run_agreement import (
    Walk,
    agreement_table,
    compare_walks,
    load_summary,
    load_walk,
    walk_of,
)
from drake_biped.cli import UserInputError

ROOT = Path(__file__).resolve().parent.parent


def _compare_runs_app():
    return load_script("apps/compare_runs.py")


def summary(fell=False, steps=11, distance=1.0, excursion=0.0, slip=5e-6) -> dict:
    return {
        "fell": fell,
        "metrics": {
            "steps_completed": steps,
            "distance_walked_m": distance,
            "zmp_excursion_max_m": excursion,
            "stance_slip_max_m": slip,
        },
    }


def human_summary(fell=False, distance=1.0, hip=0.03, torso=2e-4, torque=130.0) -> dict:
    return {
        "fell": fell,
        "task": "HumanWalking",
        "metrics": {
            "output_rms": {"hip_velocity": hip, "torso": torso, "swing_knee": 1e-3},
            "peak_torque_Nm": {"left_hip_motor": torque, "right_hip_motor": torque / 2},
            "com_initial_m": [-0.1, 0.9],
            "com_final_m": [-0.1 + distance, 0.9],
        },
    }


def zmp(**changed) -> Walk:
    return walk_of(summary(**changed), "run")


def human(steps=6, **changed) -> Walk:
    return walk_of(human_summary(**changed), "run", steps)


def verdicts(a, b, rtol=0.01) -> dict[str, bool]:
    return {row.label: row.ok for row in compare_walks(a, b, rtol)}


def test_alike_runs_agree_and_zeros_count_as_equal():
    rows = compare_walks(zmp(), zmp(distance=1.005, slip=5.04e-6))
    assert all(row.ok for row in rows)
    assert rows[2].relative_difference == pytest.approx(0.005 / 1.005)
    assert rows[3].relative_difference == 0.0  # ZMP excursion 0 in both


@pytest.mark.parametrize(
    "changed, label",
    [
        ({"fell": True}, "fell"),
        ({"steps": 10}, "steps completed"),
        ({"distance": 0.98}, "distance walked [m]"),
        ({"excursion": 1e-4}, "ZMP excursion max [mm]"),
        ({"slip": 5.2e-6}, "stance slip max [um]"),
    ],
)
def test_each_figure_can_fail_alone(changed, label):
    result = verdicts(zmp(), zmp(**changed))
    assert [name for name, ok in result.items() if not ok] == [label]


@pytest.mark.parametrize(
    "changed, label",
    [
        ({"fell": True}, "fell"),
        ({"steps": 5}, "steps walked"),
        ({"distance": 0.98}, "distance walked [m]"),
        ({"hip": 0.031}, "hip velocity RMS [mm/s]"),
        ({"torso": 2.1e-4}, "torso RMS [mrad]"),
        ({"torque": 133.0}, "peak torque [N m]"),
    ],
)
def test_each_human_walk_figure_can_fail_alone(changed, label):
    assert all(row.ok for row in compare_walks(human(), human(distance=1.005, torque=130.5)))
    result = verdicts(human(), human(**changed))
    assert [name for name, ok in result.items() if not ok] == [label]


def test_records_that_cannot_be_compared_are_one_line_errors():
    with pytest.raises(UserInputError, match="is a human-inspired walk, .* a ZMP walk"):
        compare_walks(human(), zmp())
    standing = {"fell": False, "task": "Stand", "metrics": {"com_drift_max_m": 1e-3}}
    with pytest.raises(UserInputError, match="task Stand is no walk"):
        walk_of(standing, "stand")
    old = human_summary()
    del old["metrics"]["output_rms"]
    with pytest.raises(UserInputError, match="no 'output_rms'"):
        walk_of(old, "old", 6)


def test_reads_a_run_folder_or_its_file_and_tabulates(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps(summary()))
    assert load_summary(tmp_path) == load_summary(tmp_path / "summary.json") == summary()
    assert load_walk(tmp_path).figures == load_walk(tmp_path / "summary.json").figures
    table = agreement_table(compare_walks(zmp(), zmp(slip=6e-6)), ("old", "new"))
    assert "| stance slip max [um] | 5 | 6 | 17 % | NO |" in table


@pytest.fixture(scope="module")
def human_record(tmp_path_factory):
    """A short human-inspired walk's record (one touchdown), as apps/simulate.py writes it."""
    from drake_biped.run import run_scenario
    from drake_biped.scenario import load_scenario

    nominal = load_scenario(ROOT / "diagrams" / "nominal_clf_qp.yaml")
    scenario = dataclasses.replace(nominal, duration=0.8)
    folder = tmp_path_factory.mktemp("human") / "a"
    run_scenario(scenario, folder, progress=False, save_figures=False)
    return folder


def test_compare_runs_compares_two_human_walk_records(human_record, tmp_path, capsys):
    # The app used to stop on KeyError 'steps_completed' (human walks have no schedule).
    compare_runs = _compare_runs_app()
    same = tmp_path / "b"
    shutil.copytree(human_record, same)
    assert compare_runs.main([str(human_record), str(same)]) == 0
    out = capsys.readouterr().out
    assert "| steps walked | 1 | 1 | 0 % | yes |" in out
    walk = load_walk(human_record)
    assert walk.figures["distance_walked_m"] > 0.3  # 0.8 s at about 0.5 m/s
    # One step less in the other record's log: the steps differ, the app says so.
    with np.load(same / "log.npz") as data:
        arrays = dict(data)
    arrays["walking_state"][:, 2] = arrays["walking_state"][0, 2]
    np.savez(same / "log.npz", **arrays)
    assert compare_runs.main([str(human_record), str(same)]) == 1
    row = next(r for r in capsys.readouterr().out.splitlines() if r.startswith("| steps walked"))
    assert row.startswith("| steps walked | 1 | 0 |") and row.endswith("| NO |")


def test_a_long_walk_one_step_short_and_two_falls_do_not_agree():
    # 100 against 101 steps is within 1 %: a count must be equal, not close.
    assert verdicts(human(steps=100), human(steps=101))["steps walked"] is False
    assert verdicts(zmp(steps=100), zmp(steps=101))["steps completed"] is False
    assert verdicts(zmp(fell=True), zmp(fell=True))["fell"] is False  # alike, yet no walk
    assert human(torque=130.0).figures["peak_torque_Nm"] == 130.0  # the most loaded joint's


def test_walking_steps_counts_the_rises_of_the_logged_count(tmp_path):
    from drake_biped.analysis.run_agreement import walking_steps

    state = np.zeros((9, 4))
    state[:, 2] = [3, 3, 4, 4, 4, 5, 5, 6, 6]  # a log that starts at count 3 (a later start)
    np.savez(tmp_path / "log.npz", walking_state=state)
    assert walking_steps(tmp_path / "log.npz") == 3
