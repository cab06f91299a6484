"""One-line errors for the user's mistakes (drake_biped/cli.py), tracebacks for ours."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from drake_biped import cli
from drake_biped.analysis.sweep import SweepFileError, load_sweep
from drake_biped.human_inspired.gait_file import GaitFileError, load_gait
from drake_biped.scenario import ScenarioError, load_scenario_string

ROOT = Path(__file__).resolve().parent.parent


def _main_raising(error: BaseException):
    def main(argv=None):
        raise error

    return main


def test_a_user_error_is_one_line_and_status_2(capsys):
    error = ScenarioError("a.yaml: 'duration' must be\npositive")
    assert cli.run(_main_raising(error), []) == cli.EXIT_USER_ERROR
    err = capsys.readouterr().err
    assert err == "error: a.yaml: 'duration' must be positive\n"


def test_an_internal_error_keeps_its_traceback():
    with pytest.raises(KeyError):
        cli.run(_main_raising(KeyError("ours")), [])


def test_bad_arguments_are_one_line(capsys):
    def main(argv=None):
        parser = cli.ArgumentParser(prog="app")
        parser.add_argument("--duration", type=cli.positive_float, required=True)
        parser.add_argument("--run", type=cli.run_folder)
        parser.parse_args(argv)
        return 0

    for argv, expected in [
        ([], "the following arguments are required: --duration"),
        (["--duration", "-1"], "'-1' must be positive"),
        (["--duration", "x"], "'x' is not a number"),
        (["--duration", "1", "--run", "/nowhere"], "is not a run folder (no summary.json)"),
        (["--duration", "1", "--bogus"], "unrecognized arguments: --bogus"),
    ]:
        assert cli.run(main, argv) == cli.EXIT_USER_ERROR
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: app: ") and expected in err, err
    assert cli.run(main, ["--duration", "1"]) == 0
    with pytest.raises(SystemExit) as exit_info:  # --help prints and exits 0, as argparse does
        cli.run(main, ["--help"])
    assert exit_info.value.code == 0


@pytest.mark.parametrize(
    "text, expected",
    [
        ("task: !Stand {\n  foo: [1,\n", "not valid YAML"),
        ("initial_pose:\n  hip_height: 1.5\n", "initial_pose: hip-ankle distance 1.4"),
        ("initial_pose:\n  hip_height: .nan\n", "must be a finite number"),
        ("plant_config:\n  time_step: -0.001\n", "time_step must be positive"),
        ("plant_config:\n  contact_model: pointy\n", "plant_config: Unknown contact_model"),
        ("simulator_config:\n  integration_scheme: nope\n", "simulator_config: Unknown"),
        ("initial_pose: 3\n", "'initial_pose' must be a mapping of keys (hip_height"),
        ("- a\n- b\n", "a scenario is a mapping"),
    ],
)
def test_scenario_mistakes_name_the_file_and_key(text, expected):
    with pytest.raises(ScenarioError) as info:
        load_scenario_string(text, source="mine.yaml")
    message = str(info.value)
    assert message.startswith("mine.yaml: ") and expected in message and "\n" not in message


def test_a_model_that_is_not_valid_urdf(tmp_path):
    urdf = tmp_path / "broken.urdf"
    urdf.write_text('<robot name="x"><link name="a"><inertial><mass value="abc"/>\n')
    with pytest.raises(ScenarioError, match=r"mine.yaml: model: model file .* is not a valid"):
        load_scenario_string(f"model: {urdf}\n", source="mine.yaml")


def test_gait_file_mistakes(tmp_path):
    path = tmp_path / "gait.yaml"
    for text, expected in [
        ("alpha: [1,\n", "while parsing"),
        ("design: 3\n", str(path)),
        ("v_hip: abc\n", str(path)),
    ]:
        path.write_text(text)
        with pytest.raises(GaitFileError, match=expected) as info:
            load_gait(path)
        assert isinstance(info.value, cli.UserInputError) and "\n" not in str(info.value)
    with pytest.raises(GaitFileError, match="not found"):
        load_gait(tmp_path / "nowhere.yaml")


def test_sweep_file_mistakes(tmp_path):
    path = tmp_path / "sweep.yaml"
    for text, expected in [
        ("controllers: [{name: a, scenario: x, bogus: 2}]\n", "unknown key 'controllers[0].bogus'"),
        ("steps: [1, x]\n", "'steps[1]' must be a int"),
        ("samples: !Gri {}\n", "unknown variant !Gri; choose one of !Grid"),
        ("controllers: [1,\n", "while parsing"),
        ("directions: [sideways]\ncontrollers: [{name: a, scenario: x}]\n", "sideways"),
    ]:
        path.write_text(text)
        with pytest.raises(SweepFileError, match=expected.replace("[", r"\[")) as info:
            load_sweep(path)
        assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)
    for shipped in sorted((ROOT / "diagrams" / "sweeps").glob("*.yaml")):
        load_sweep(shipped)  # the shipped sweeps pass the checks


def test_every_app_goes_through_cli_run():
    apps = sorted((ROOT / "apps").glob("*.py"))
    missing = [p.name for p in apps if "cli.run(main" not in p.read_text()]
    assert not missing, f"apps whose main does not go through cli.run: {missing}"


def test_an_app_argument_mistake_in_a_subprocess():
    result = subprocess.run(
        [sys.executable, str(ROOT / "apps" / "redraw.py"), "/nowhere"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == cli.EXIT_USER_ERROR
    assert result.stderr.count("\n") == 1 and "is not a run folder" in result.stderr


def test_a_zmp_margin_wider_than_the_sole():
    """Found by the fuzz test (another seed): the sole's ZMP bounds crossed at build time."""
    text = (ROOT / "diagrams" / "human_walking_amber3.yaml").read_text()
    assert "zmp_margin: 0.01" in text
    with pytest.raises(ScenarioError, match="mine.yaml: task.zmp_margin must be below half"):
        load_scenario_string(text.replace("zmp_margin: 0.01", "zmp_margin: 3"), source="mine.yaml")
