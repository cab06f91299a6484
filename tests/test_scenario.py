"""Scenario files: every file in diagrams/ loads; bad input fails with a message that says where."""

from pathlib import Path

import pytest
from script_modules import load_script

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
        (  # YAML 1.1 reads an exponent without a sign as text
            "task: !HumanWalking {angular_momentum: {relaxation_weight: 1.0e6}}",
            "'task.angular_momentum.relaxation_weight' must be a float, got '1.0e6' .str.: "
            "YAML reads an exponent without a sign as text, write 1000000.0 or 1.0e.6$",
        ),
        ("controller: {qp: {epsilon: [1, 2]}}", "'controller.qp.epsilon' must be a float"),
        ("seed: 1", "unknown key 'seed'"),  # nothing random: no seed
        (
            "task: !ZmpWalking {planner: {horizon_steps: 1.5}}",
            "'task.planner.horizon_steps' must be a int",
        ),
        ("model: models/nope.urdf", "model file 'models/nope.urdf' not found"),
        ("model: package://other/x.urdf", "unknown package 'other'"),
        ("task: !Fly {}", "'task': unknown variant !Fly; choose one of !Stand, !ZmpWalking"),
        ("controller: {kind: stand}", "unknown key 'controller.kind'"),
        # Fields that do not apply to a task are errors naming them.
        (
            "task: !Stand {gait: {num_steps: 2}}",
            "unknown key 'task.gait'; task .!Stand. takes: no keys",
        ),
        (
            "task: !UnifiedZmpWalking {mpc: {replan_period: 0.1}}",
            "unknown key 'task.mpc.replan_period'",
        ),
        ("task: !UnifiedZmpWalking {mpc: {solver: osqp}}", "unknown key 'task.mpc.solver'"),
        ("task: !ZmpWalking {synthesis_zmp: current}", "unknown key 'task.synthesis_zmp'"),
        ("task: !UnifiedZmpWalking {synthesis_zmp: later}", "synthesis_zmp 'later' is not one of"),
        (
            "push: {force: 10.0, trigger: !AtPhase {tau: 0.2}}",
            "!AtPhase needs a task with a phase; !Stand has none",
        ),
        ("push: {trigger: !AtTime {tau: 0.2}}", "unknown key 'push.trigger.tau'"),
        ("controller: {qp: {solver: gurobi}}", "solver 'gurobi' is not one of"),
        ("duration: -1", "duration must be positive"),
        ("controller: {period: 0.0015}", "must be a multiple of plant_config.time_step"),
        ("simulator_config: {start_time: 5.0}", "start_time must be 0"),
        ("controller: {qp: {torque_regularization: -1.0}}", "torque_regularization must be >= 0"),
        ("task: !ZmpWalking {switching: {load_time: 0.0}}", "task.switching: .*load_time"),
        ("metrics: {fall_hip_height: -5.0}", "fall_hip_height must be positive"),
        (
            "task: !ZmpWalking {planner: {horizon_steps: 1}}",
            "task.planner: MpcConfig.horizon_steps must be >= 2",
        ),
        (
            "task: !ZmpWalking {planner: {replan_period: 0.0}}",
            "task.planner.replan_period must be positive",
        ),
        (
            "controller: {qp: {zmp_back: -0.03}}\ntask: !ZmpWalking {gait: {zmp_back: -0.05}}",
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


def test_lipm_settings_mirror_the_mpc_config():
    """LipmConfig lists MpcConfig's problem fields, with the same defaults (one source of the
    MPC's numbers: mpc_config passes every field on by name)."""
    import dataclasses

    from drake_biped.planning.lipm_mpc_problem import MpcConfig
    from drake_biped.tasks.zmp_tracking import LipmConfig

    mpc = {f.name: f.default for f in dataclasses.fields(MpcConfig)}
    for f in dataclasses.fields(LipmConfig):
        assert mpc[f.name] == f.default, f.name
    config = LipmConfig(horizon_steps=12, w2=0.3).mpc_config(0.7, "osqp")
    assert (config.horizon_steps, config.w2, config.com_height, config.solver) == (
        12,
        0.3,
        0.7,
        "osqp",
    )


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
    text = f"controller: {{qp: {qp}}}\ntask: !ZmpWalking {{gait: {gait}}}"
    with pytest.raises(ScenarioError, match="must lie within the CLF-QP's"):
        load_scenario_string(text, source="test.yaml")


def test_new_options_load_and_bad_values_name_the_key():
    text = (
        "controller: {qp: {clf_rate: eq33}}\n"
        "task: !UnifiedZmpWalking {synthesis_zmp: source, mpc: {cost: source, w3: 0.2}}"
    )
    s = load_scenario_string(text)
    assert s.task.synthesis_zmp == "source" and s.controller.qp.clf_rate == "eq33"
    assert s.task.mpc.mpc_config(0.6).cost == "source" and s.task.mpc.mpc_config(0.6).w3 == 0.2
    with pytest.raises(ScenarioError, match="MpcConfig.cost"):
        load_scenario_string("task: !ZmpWalking {planner: {cost: zmp}}")
    with pytest.raises(ScenarioError, match="clf_rate"):
        load_scenario_string("controller: {qp: {clf_rate: fast}}")


STUDIES = sorted((Path(__file__).parent.parent / "diagrams" / "studies").glob("*.yaml"))


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_every_study_scenario_loads(path):
    assert load_scenario(path).name == path.stem


def test_the_separate_planner_needs_a_positive_replan_period():
    with pytest.raises(ScenarioError, match="replan_period must be positive"):
        load_scenario_string("task: !ZmpWalking {planner: {replan_period: 0.0}}")


def test_a_scenario_of_the_former_schema_migrates_to_task_variants():
    """apps/migrate_scenario.py: controller.kind and the top-level gait/planner become the
    task variant; the unified QP's mpc drops the planner-only fields."""
    module = load_script("apps/migrate_scenario.py")
    old = (
        "gait:\n  num_steps: 2\n  zmp_back: -0.035\nplanner:\n  horizon_steps: 20\n"
        "  replan_period: 0.1\ncontroller:\n  kind: unified_qp\n  synthesis_zmp: current\n"
        "  qp:\n    zmp_back: -0.035\n    epsilon: 40.0\n"
    )
    scenario = load_scenario_string(module.migrate(old))
    assert type(scenario.task).__name__ == "UnifiedZmpWalking"
    assert scenario.task.gait.num_steps == 2 and scenario.task.mpc.horizon_steps == 20
    assert scenario.task.synthesis_zmp == "current" and scenario.controller.qp.epsilon == 40.0
    assert scenario.controller.qp.zmp_back is None  # the gait's, no longer repeated
    assert module.migrate(module.migrate(old)) == module.migrate(old)  # migrated: left alone


def test_a_signed_exponent_is_a_number():
    """The fix the unsigned-exponent error suggests loads the same number."""
    path = Path(__file__).parent.parent / "diagrams" / "nominal_clf_k_qp.yaml"
    text = path.read_text()
    assert "relaxation_weight: 1000000.0" in text
    signed = load_scenario_string(text.replace("1000000.0", "1.0e+6"), "signed.yaml", "signed")
    assert signed.task.angular_momentum.relaxation_weight == 1e6
    assert signed.task.angular_momentum == load_scenario(path).task.angular_momentum


@pytest.mark.parametrize(
    "text, message",
    [
        (  # an upper-case E is an exponent too
            "duration: 1.0E1",
            "'duration' must be a float, got '1.0E1' (str): YAML reads an exponent without a "
            "sign as text, write 10.0 or 1.0e+1",
        ),
        ("duration: '1.5'", "'duration' must be a float, got '1.5' (str)"),  # no exponent
        (  # an int field's text is not told to become a float
            "task: !ZmpWalking {planner: {horizon_steps: 1e3}}",
            "'task.planner.horizon_steps' must be a int, got '1e3' (str)",
        ),
    ],
)
def test_the_exponent_hint_only_where_it_is_the_fix(text, message):
    with pytest.raises(ScenarioError) as error:
        load_scenario_string(text, source="test.yaml")
    assert str(error.value).endswith(message)
