"""The 100-step walks (issue 14): each walking scenario's variant, and the study's measures."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from pydrake.common.yaml import yaml_dump_typed
from script_modules import load_script

from drake_biped.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parent.parent
STUDIES = ROOT / "diagrams" / "studies"
# Every walking scenario and its 100-step variant.
VARIANTS = {
    "zmp_walking.yaml": "zmp_walking_100.yaml",
    "unified_qp.yaml": "unified_qp_100.yaml",
    "human_walking.yaml": "human_walking_100.yaml",
    "nominal_clf_k_qp.yaml": "clf_k_qp_100.yaml",
}
STEP_TIME = 0.58  # [s] the human-inspired walks' measured step (33 steps in 19 s)


def _study():
    return load_script("diagrams/studies/long_walks.py")


def _dump(scenario: Scenario) -> str:
    return yaml_dump_typed(scenario)


@pytest.mark.parametrize(("base", "variant"), VARIANTS.items())
def test_each_walking_scenario_has_a_100_step_variant_that_differs_only_in_length(base, variant):
    a, b = load_scenario(ROOT / "diagrams" / base), load_scenario(STUDIES / variant)
    gait = getattr(b.task, "gait", None)
    if hasattr(gait, "num_steps"):  # a scheduled walk: 100 steps and the time to walk them
        assert gait.num_steps == 100
        per_step = gait.t_ss + gait.t_ds
        assert b.duration >= gait.initial_ds + (gait.num_steps + 1) * per_step
        task = dataclasses.replace(
            b.task, gait=dataclasses.replace(gait, num_steps=a.task.gait.num_steps)
        )
    else:  # the human-inspired walk never stops: long enough for 100 of its steps
        assert b.duration >= 100 * STEP_TIME
        task = b.task
    same = dataclasses.replace(b, name=a.name, duration=a.duration, task=task)
    assert _dump(same) == _dump(a)


def test_the_study_measures_memory_steps_and_the_record(tmp_path, capsys):
    """A 0.2 s stand through the whole study: one row, the RSS samples saved, 0 steps."""
    scenario = tmp_path / "short_stand.yaml"
    scenario.write_text("name: short_stand\ntask: !Stand {}\nduration: 0.2\n")
    study = _study()
    assert study.rss_mib() > 10  # this process's resident memory [MiB]
    assert study.main([str(scenario), "--output", str(tmp_path / "out")]) == 0
    row = capsys.readouterr().out.strip().splitlines()[-1]
    cells = [c.strip() for c in row.split("|")[1:-1]]
    assert cells[:5] == ["short_stand", "0", "False", "0", "0.2"]
    assert all(c != "n/a" for c in cells)  # reload and figure times measured
    out = tmp_path / "out" / "short_stand"
    assert (out / "rss.csv").read_text().startswith("wall_s,rss_mib")
    assert (out / "com.png").is_file()  # the figures were drawn
    # The table is rebuilt from the saved record alone.
    assert study.main([str(scenario), "--output", str(tmp_path / "out"), "--table-only"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == row


def test_the_memory_sampler_samples_until_stopped():
    import time

    sampler = _study().MemorySampler(period=0.01)
    sampler.start()
    time.sleep(0.2)
    sampler.stop()
    count = len(sampler.samples)
    assert count >= 5 and all(m > 10 for _, m in sampler.samples)
    time.sleep(0.05)
    assert len(sampler.samples) == count  # stopped
