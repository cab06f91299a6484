"""Scenario files: every file in diagrams/ loads; bad input fails with a message that says where."""

from pathlib import Path

import pytest

from drake_biped.scenario import ScenarioError, load_scenario, load_scenario_string

DIAGRAMS = sorted((Path(__file__).parent.parent / "diagrams").glob("*.yaml"))


@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: p.stem)
def test_every_scenario_loads(path):
    scenario = load_scenario(path)
    assert scenario.name == path.stem
    assert scenario.duration > 0


@pytest.mark.parametrize(
    "text, message",
    [
        ("controller: {qp: {epsilon: 5, foo: 1}}", "unknown key 'controller.qp.foo'"),
        ("plant_config: {time_stp: 0.001}", "unknown key 'plant_config.time_stp'"),
        ("durration: 3", "unknown key 'durration'"),
        ("duration: abc", "'duration' must be a float"),
        ("controller: {qp: {epsilon: [1, 2]}}", "'controller.qp.epsilon' must be a float"),
        ("seed: 1.5", "'seed' must be a int"),
        ("model: models/nope.urdf", "model file 'models/nope.urdf' not found"),
        ("model: package://other/x.urdf", "unknown package 'other'"),
        ("controller: {kind: fly}", "controller.kind 'fly' is not one of"),
        ("controller: {qp: {solver: gurobi}}", "solver 'gurobi' is not one of"),
        ("duration: -1", "duration must be positive"),
        ("controller: {period: 0.0015}", "must be a multiple of plant_config.time_step"),
        ("simulator_config: {start_time: 5.0}", "start_time must be 0"),
        ("controller: {qp: {torque_regularization: -1.0}}", "torque_regularization must be >= 0"),
        ("controller: {switching: {load_time: 0.0}}", "controller.switching: .*load_time"),
        ("metrics: {fall_hip_height: -5.0}", "fall_hip_height must be positive"),
        (
            "controller: {kind: zmp_walking}\nplanner: {horizon_steps: 1}",
            "planner: MpcConfig.horizon_steps must be >= 2",
        ),
        (
            "controller: {kind: zmp_walking, qp: {zmp_back: -0.03}}\ngait: {zmp_back: -0.05}",
            "must lie within the CLF-QP's",
        ),
    ],
)
def test_bad_input_names_the_key(text, message):
    pattern = message.replace("(", r"\(").replace("[", r"\[").replace("'", "'")
    with pytest.raises(ScenarioError, match=pattern):
        load_scenario_string(text, source="test.yaml")


def test_missing_scenario_file():
    with pytest.raises(ScenarioError, match="scenario file 'nowhere.yaml' not found"):
        load_scenario("nowhere.yaml")


def test_loading_does_not_share_mutable_defaults():
    a = load_scenario_string("duration: 1")
    b = load_scenario_string("duration: 2")
    assert a.controller.qp is not b.controller.qp


@pytest.mark.parametrize(
    "qp, gait",
    [("{zmp_back: -0.03}", "{zmp_back: -0.05}"), ("{zmp_front: 0.12}", "{zmp_front: 0.135}")],
    ids=["back", "front"],
)
def test_both_mpc_zmp_bounds_must_lie_within_the_qps(qp, gait):
    text = f"controller: {{kind: zmp_walking, qp: {qp}}}\ngait: {gait}"
    with pytest.raises(ScenarioError, match="must lie within the CLF-QP's"):
        load_scenario_string(text, source="test.yaml")


def test_new_options_load_and_bad_values_name_the_key():
    text = (
        "controller: {kind: unified_qp, synthesis_zmp: source, qp: {clf_rate: eq33}}\n"
        "planner: {cost: source, w3: 0.2}"
    )
    s = load_scenario_string(text)
    assert s.controller.synthesis_zmp == "source" and s.controller.qp.clf_rate == "eq33"
    assert s.planner.mpc_config(0.6).cost == "source" and s.planner.mpc_config(0.6).w3 == 0.2
    with pytest.raises(ScenarioError, match="MpcConfig.cost"):
        load_scenario_string("controller: {kind: zmp_walking}\nplanner: {cost: zmp}")
    with pytest.raises(ScenarioError, match="clf_rate"):
        load_scenario_string("controller: {qp: {clf_rate: fast}}")


STUDIES = sorted((Path(__file__).parent.parent / "diagrams" / "studies").glob("*.yaml"))


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_every_study_scenario_loads(path):
    assert load_scenario(path).name == path.stem


def test_the_separate_planner_needs_a_positive_replan_period():
    with pytest.raises(ScenarioError, match="replan_period must be positive"):
        load_scenario_string("controller: {kind: zmp_walking}\nplanner: {replan_period: 0.0}")
