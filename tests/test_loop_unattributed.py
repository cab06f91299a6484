"""diagrams/studies/loop_unattributed.py: the bare plant with the loop's pieces added one at a
time replays the same torques to the same state (what makes its A/B differences the pieces'
cost), and the plant-step probe runs in the closed loop and the replay. No timing assertion."""

from pathlib import Path

import numpy as np
from script_modules import load_script

from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def _study():
    return load_script("diagrams/studies/loop_unattributed.py")  # (LoopProfiler: by name)


def _scenario():
    return load_scenario(ROOT / "diagrams" / "studies" / "zmp_walking_daqp.yaml")


def test_every_piece_leaves_the_plant_state_as_the_bare_replay():
    study = _study()
    rows = study.measure(_scenario(), 0.2, 1)
    assert list(rows) == [label for label, _ in study.CONFIGS]
    assert [label for label, row in rows.items() if not row["same_state"]] == []
    assert rows["bare"]["python_us"] == 0.0
    for label in ("COM sensor + logger", "foot wrench sensor + loggers", "controller shell"):
        assert rows[label]["python_us"] > 0.0, label  # their Python callbacks were timed


def test_the_bare_replay_is_the_closed_loop_to_the_bit():
    # The probe compares the plant's step on the same contact problems in both.
    study = _study()
    scenario = _scenario()
    log, sizes = study.closed_loop_log(scenario, 0.2)
    simulator, plant, end, _ = study.build(scenario, log, sizes, lambda bare: None)
    simulator.AdvanceTo(end)
    q = plant.GetPositions(plant.GetMyContextFromRoot(simulator.get_context()))
    assert end == log.t[-1]
    assert np.array_equal(q, log.q[-1])


def test_plant_step_probe_in_the_closed_loop_and_the_replay():
    study = _study()
    scenario = _scenario()
    log, sizes = study.closed_loop_log(scenario, 0.2)
    configs = tuple(c for c in study.CONFIGS if c[0] in ("bare", "all pieces (shells)"))
    probe = study.probe_plant_step(scenario, log, sizes, 0.2, 1, configs)
    assert list(probe) == ["closed loop", "bare", "all pieces (shells)"]
    assert all(row["step_us"] > 0.0 for row in probe.values())
