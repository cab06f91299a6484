import json

import pytest

from drake_biped.analysis.run_agreement import agreement_table, compare_walks, load_summary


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


def verdicts(a, b, rtol=0.01) -> dict[str, bool]:
    return {row.label: row.ok for row in compare_walks(a, b, rtol)}


def test_alike_runs_agree_and_zeros_count_as_equal():
    rows = compare_walks(summary(), summary(distance=1.005, slip=5.04e-6))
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
    result = verdicts(summary(), summary(**changed))
    assert [name for name, ok in result.items() if not ok] == [label]


def test_reads_a_run_folder_or_its_file_and_tabulates(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps(summary()))
    assert load_summary(tmp_path) == load_summary(tmp_path / "summary.json") == summary()
    table = agreement_table(compare_walks(summary(), summary(slip=6e-6)), ("old", "new"))
    assert "| stance slip max [um] | 5 | 6 | 17 % | NO |" in table
