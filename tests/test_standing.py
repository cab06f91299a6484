"""A 2 s standing simulation in the contact simulation, through the run records."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from drake_biped.run import run_scenario
from drake_biped.scenario import AtTime, PushConfig, load_scenario, load_scenario_string

STAND = Path(__file__).parent.parent / "diagrams" / "stand.yaml"


@pytest.fixture(scope="module")
def stand_run(tmp_path_factory):
    scenario = dataclasses.replace(load_scenario(STAND), duration=2.0)
    return run_scenario(scenario, tmp_path_factory.mktemp("stand"), progress=False)


@pytest.mark.slow
def test_standing_keeps_the_com_within_5_mm(stand_run):
    summary = stand_run.summary
    assert not summary["fell"]
    assert summary["qp_failures"] == 0
    assert summary["sim_time_s"] == pytest.approx(2.0)
    assert summary["metrics"]["com_drift_max_m"] < 0.005  # issue 2's bound
    # ... and the exact CLF penalty's: without it the COM sags ~3 mm in 2 s, with it ~0.05 mm.
    assert summary["metrics"]["com_drift_max_m"] < 2e-4
    assert np.all(np.isfinite(stand_run.log.u))


@pytest.mark.slow
def test_measured_ground_reaction_carries_the_weight(stand_run):
    plant = stand_run.built.plant
    weight = plant.CalcTotalMass(plant.CreateDefaultContext()) * 9.81
    late = stand_run.log.t > 1.0
    fz = stand_run.log.foot_wrench[late, :, 1].sum(axis=1)
    np.testing.assert_allclose(fz, weight, rtol=0.01)
    # Each foot's center of pressure stays on its sole.
    zmp = -stand_run.log.foot_wrench[late, :, 2] / stand_run.log.foot_wrench[late, :, 1]
    assert np.all((zmp > -0.0508) & (zmp < 0.1524))


@pytest.mark.slow
def test_run_record_files(stand_run):
    out = stand_run.output_dir
    names = (
        "log.npz",
        "summary.json",
        "diagram.dot",
        "diagram.png",
        "torques.png",
        "ground_reaction.png",
    )
    for name in names:
        assert (out / name).is_file(), name
    log = np.load(out / "log.npz")
    for key in ("t", "q", "v", "u", "q_names", "v_names", "u_names", "model_file", "foot_wrench"):
        assert key in log.files, key
    assert log["foot_wrench"].shape == (len(log["t"]), 2, 3)
    assert log["q"].shape == (len(log["t"]), 9)
    summary = json.loads((out / "summary.json").read_text())
    for key in ("real_time_factor", "tick_median_us", "tick_p99_us", "qp_failures", "fell"):
        assert key in summary, key


@pytest.mark.slow
def test_a_shove_makes_a_fall_and_the_record_says_so(tmp_path):
    scenario = load_scenario(STAND)
    shove = PushConfig(force=2000.0, trigger=AtTime(time=0.2), duration=0.2)
    scenario = dataclasses.replace(scenario, duration=3.0, push=shove)
    result = run_scenario(scenario, tmp_path, progress=False, save_figures=False)  # (not read)
    assert result.summary["fell"]
    assert result.summary["stopped_early"]
    assert result.summary["fall"]["time"] < 3.0
    assert (tmp_path / "log.npz").is_file()  # nothing lost on a fall


@pytest.mark.slow
def test_meshcat_run_writes_the_static_recording(tmp_path):
    from pydrake.geometry import StartMeshcat

    scenario = dataclasses.replace(load_scenario(STAND), duration=0.2)
    meshcat = StartMeshcat()
    result = run_scenario(
        scenario, tmp_path, visualize="meshcat", meshcat=meshcat, progress=False, save_figures=False
    )
    html = (tmp_path / "meshcat.html").read_text()
    assert "<html" in html.lower() and len(html) > 10_000
    assert not result.summary["fell"]


@pytest.mark.slow
def test_a_saved_record_is_judged_and_drawn_again_alike(stand_run, tmp_path):
    """Records apart from runs: the log read back from log.npz and the scenario alone give the
    same metrics and every figure again."""
    from drake_biped.analysis import figures
    from drake_biped.analysis.judge import judge, run_geometry
    from drake_biped.analysis.records import load_log

    scenario = stand_run.built.scenario
    log = load_log(stand_run.output_dir / "log.npz")
    assert log.tracked == ("com_x", "com_z", "torso_pitch")
    found, _ = judge(log, run_geometry(scenario))
    assert found == json.loads((stand_run.output_dir / "summary.json").read_text())["metrics"]
    figures.save_all(scenario, log, tmp_path)
    for name in ("com", "torques", "joint_angles", "output_tracking", "tick_times"):
        assert (tmp_path / f"{name}.png").is_file(), name


@pytest.mark.slow
@pytest.mark.parametrize("limit", [None, 30.0], ids=["model_limits", "30Nm"])
def test_the_heavy_model_stands_on_its_own_torque_limits(tmp_path, limit):
    """amber3_human.urdf (79.8 kg): with the default torque limits (the model's, 300 N m) it
    stands; with the source's 30 N m it falls with no QP failure at all, and the diagnostics
    flag the ticks where the CLF was relaxed with torques at their limit."""
    qp = "" if limit is None else f"controller: {{qp: {{torque_limit: {limit}}}}}\n"
    text = f"model: package://drake_biped/amber3_human.urdf\nduration: 1.0\ntask: !Stand {{}}\n{qp}"
    scenario = load_scenario_string(text)
    summary = run_scenario(scenario, tmp_path, progress=False, save_figures=False).summary
    assert summary["qp_failures"] == 0
    if limit is None:
        assert not summary["fell"] and summary["relaxed_at_torque_limit_ticks"] == 0
        assert summary["metrics"]["com_drift_max_m"] < 2e-4
    else:
        assert summary["fell"] and summary["relaxed_at_torque_limit_ticks"] > 100
