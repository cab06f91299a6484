"""apps/bench.py's run and backend selection (--controllers, --backends): the chosen subset in
the bench's order, and a usage error for an unknown name or a partial table for the README;
--from: a saved run rendered again (the README's table, the figure)."""

import json

import pytest
from script_modules import load_script

from drake_biped import cli
from drake_biped.bench import tick


@pytest.fixture(scope="module")
def bench_app():
    return load_script("apps/bench.py")


def test_the_chosen_runs_and_backends_reach_bench_ticks(bench_app, monkeypatch, tmp_path):
    seen = {}

    def fake_bench_ticks(runs, backends, output=None, scale=1.0):
        seen.update(runs=runs, backends=backends, scale=scale)
        return []

    monkeypatch.setattr(tick, "bench_ticks", fake_bench_ticks)
    monkeypatch.setattr(tick, "timing_markdown", lambda rows, command, backend_rows: "")
    monkeypatch.setattr("drake_biped.bench.qp_backends.compare_backends", lambda qps: [])
    monkeypatch.setattr("drake_biped.bench.qp_backends.load_qps", lambda path: [])
    argv = ["--ticks", "--output", str(tmp_path), "--scale", "0.1"]
    argv += ["--controllers", "zmp_walking", "stand", "--backends", "clarabel"]
    assert bench_app.main(argv) == 0
    # the bench's own order, whatever the order given
    assert [run[1] for run in seen["runs"]] == ["stand", "zmp_walking"]
    assert seen["backends"] == ("clarabel",) and seen["scale"] == 0.1


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--controllers", "stnd"], "unknown stnd"),
        (["--backends", "quadprog"], "unknown quadprog"),
        (["--backends", "daqp", "--readme", "README.md"], "--readme writes the whole table"),
    ],
)
def test_a_wrong_selection_is_a_usage_error(bench_app, tmp_path, argv, message):
    with pytest.raises(cli.ArgumentError, match=message):  # one line through cli.run
        bench_app.main(["--ticks", "--output", str(tmp_path), *argv])


def _row(controller, backend, tick=120.0, p99=200.0):
    pieces = {f"closed_{p}_us": tick / 5 for p in ("evaluate", "assemble", "update", "solve")}
    return {
        "controller": controller,
        "backend": backend,
        "load_1min": 0.5,
        **pieces,
        "closed_bookkeeping_us": tick / 5,
        "closed_tick_median_us": tick,
        "closed_tick_p99_us": p99,
        "closed_on_core_p99_us": p99,
        "closed_off_core_fraction": 0.0,
        "closed_plant_step_us": 160.0,
        "closed_rest_of_loop_us": 400.0,
        "closed_tick_per_plant_step": tick / 160.0,
        "closed_real_time_factor": 1.9,
        "closed_sim_time_s": 3.0,
        "closed_qp_failures": 0,
        "closed_fallbacks": 0,
        "closed_fell": False,
        **{f"tight_{k}": 1.0 for k in ("tick_median_us", "evaluate_us", "assemble_us")},
        **{f"tight_{k}": 1.0 for k in ("update_us", "solve_us")},
    }


def test_the_targets_drawn_are_the_issues():
    from drake_biped.bench.timing_figure import tick_target_us

    assert tick_target_us("CLF-QP, ZMP walk", "daqp") == 150.0
    assert tick_target_us("CLF-QP, standing", "clarabel") == 300.0
    assert tick_target_us("unified QP", "daqp") == 300.0
    assert tick_target_us("CLF-K-QP, set B", "daqp") == 200.0
    assert tick_target_us("human-inspired CLF-QP, set B", "daqp") == 200.0
    assert tick_target_us("unified QP", "clarabel") is None
    assert tick_target_us("CLF-QP, standing", "osqp") is None


def test_a_saved_run_renders_the_readme_section_and_the_figure_again(bench_app, tmp_path):
    """--from: the table of a saved ticks.json between the README's markers, and the figure
    beside it (docs/figures/timing.png), nothing measured; a file that is not one is refused."""
    rows = [_row("CLF-QP, ZMP walk", "daqp"), _row("CLF-QP, ZMP walk", "osqp", 300.0, 2500.0)]
    command = "python apps/bench.py --ticks --scale 0.3 --readme README.md"
    saved = tmp_path / "ticks.json"
    saved.write_text(json.dumps({"command": command, "backends": [], "ticks": rows}))
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{tick.TIMING_BEGIN}\nold table\n{tick.TIMING_END}\nrest\n")
    argv = ["--ticks", "--from", str(saved), "--readme", str(readme), "--output", str(tmp_path)]
    assert bench_app.main(argv) == 0
    text = readme.read_text()
    assert "old table" not in text and text.startswith("intro\n") and text.endswith("rest\n")
    assert f"Measured by `{command}`" in text and "| CLF-QP, ZMP walk | osqp | 300 / 2500" in text
    for figure in (tmp_path / "ticks.png", tmp_path / "docs" / "figures" / "timing.png"):
        assert figure.read_bytes()[:4] == b"\x89PNG"
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"ticks": rows}))
    with pytest.raises(cli.ArgumentError, match="not a --ticks run's ticks.json"):
        bench_app.main(["--ticks", "--from", str(wrong), "--output", str(tmp_path)])
    with pytest.raises(cli.ArgumentError, match="no file"):
        bench_app.main(["--ticks", "--from", str(tmp_path / "none.json")])
    with pytest.raises(cli.ArgumentError, match="renders the saved run whole"):
        bench_app.main(["--ticks", "--from", str(saved), "--backends", "daqp"])
