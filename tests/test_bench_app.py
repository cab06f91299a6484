"""apps/bench.py's run and backend selection (--controllers, --backends): the chosen subset in
the bench's order, and a usage error for an unknown name or a partial table for the README."""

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
