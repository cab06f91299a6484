"""Push-robustness sweeps: the sweep file, the rows file, a killed sweep resumed, Ray."""

import csv
import dataclasses
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drake_biped.analysis.sweep import (
    ROW_FIELDS,
    RandomSamples,
    Rho,
    RowWriter,
    SweepRunner,
    TimeInStep,
    controller_of,
    load_sweep,
    own_settings,
    pending_runs,
    read_rows,
    sweep_runs,
)

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ROOT / "diagrams" / "sweeps"
SMOKE = SWEEPS / "smoke.yaml"
SMOKE_HUMAN = SWEEPS / "smoke_human.yaml"


def test_sweep_files_load_and_expand_to_distinct_runs():
    for path in sorted((ROOT / "diagrams" / "sweeps").glob("*.yaml")):
        sweep = load_sweep(path)
        runs = sweep_runs(sweep)
        assert len({r.key for r in runs}) == len(runs), path
    smoke = sweep_runs(load_sweep(SMOKE))
    assert len(smoke) == 4
    assert {r.force for r in smoke} == {20.0, 60.0, -20.0, -60.0}


def test_the_default_sweep_has_every_controller_on_its_own_pushes_coarse_to_fine():
    sweep = load_sweep(SWEEPS / "default.yaml")
    runs = sweep_runs(sweep)
    names = [c.name for c in sweep.controllers]
    assert {r.controller for r in runs} == set(names) and len(names) == 4
    for name in names:
        mine = [r for r in runs if r.controller == name]
        samples, steps, _, _ = own_settings(sweep, controller_of(sweep, name))
        assert len(mine) >= 1000
        assert {r.impulse for r in mine} == set(samples.impulses)
        assert {r.step for r in mine} == set(steps)
        # the first 32 runs of a controller span the whole grid: both ends of its impulses and
        # phases, both directions
        first = mine[:32]
        for axis, values in (("impulse", samples.impulses), ("phase", samples.phases)):
            seen = {getattr(r, axis) for r in first}
            assert min(values) in seen and max(values) in seen, (name, axis)
        assert {r.direction for r in first} == {"forward", "backward"}
    assert [r.controller for r in runs[:4]] == names  # the controllers alternate
    human = controller_of(sweep, "clf_qp")
    assert isinstance(human.phase, Rho) and 35.0 in human.samples.impulses
    assert 0.21 in human.samples.phases and human.mark_chapter_push


def test_random_samples_follow_the_seed():
    sweep = load_sweep(SMOKE)
    sweep.samples = RandomSamples(count=5, impulse=[1.0, 9.0], duration=[0.05, 0.2])
    first, again = sweep_runs(sweep), sweep_runs(sweep)
    assert first == again and len(first) == 2 * 5  # 2 directions x 5 samples
    assert all(1.0 <= r.impulse <= 9.0 and 0.05 <= r.duration <= 0.2 for r in first)
    sweep.seed = 1
    assert sweep_runs(sweep) != first


def test_a_partly_written_last_row_is_dropped_and_its_run_is_pending(tmp_path):
    sweep = load_sweep(SMOKE)
    runs = sweep_runs(sweep)
    results = tmp_path / "rows.csv"
    writer = RowWriter(results)
    row = {f: 0.0 for f in ROW_FIELDS} | {"key": runs[0].key, "error": "", "fall_reason": ""}
    writer.write(row)
    writer.close()
    with open(results, "a") as f:
        f.write(runs[1].key + ",zmp_sep")  # killed in the middle of a line
    assert [r["key"] for r in read_rows(results)] == [runs[0].key]
    assert results.read_text().endswith("\n")
    assert pending_runs(sweep, results) == runs[1:]


def test_a_runner_logs_what_its_task_is_judged_by():
    # The registry's judged_outputs: the human-inspired walk's momentum k, no ZMP walker's.
    for stem, phase, judged in (
        ("zmp_walking", TimeInStep(), []),
        ("nominal_clf_k_qp", Rho(), ["centroidal_momentum"]),
    ):
        runner = SweepRunner(ROOT / "diagrams" / f"{stem}.yaml", phase, 0, checkpoint=False)
        assert sorted(runner.built.loggers) == sorted(["diagnostics", "state", *judged]), stem


def test_a_run_that_raises_gives_a_row_with_its_error():
    sweep = load_sweep(SMOKE)
    spec = sweep_runs(sweep)[0]
    runner = SweepRunner(ROOT / "diagrams" / "zmp_walking.yaml", TimeInStep(), 0)
    bad = type(spec)(spec.controller, spec.direction, 99, spec.impulse, spec.duration, 0.5)
    row = runner.run(bad)
    assert "step 99 is not one of" in row["error"] and math.isnan(row["survived"])


def _app(*args):
    return [sys.executable, str(ROOT / "apps" / "push_map.py"), "--sweep", str(SMOKE), *args]


def _deterministic(rows):
    return sorted(({k: v for k, v in r.items() if k != "wall_time"} for r in rows), key=str)


@pytest.fixture(scope="module")
def resumed(tmp_path_factory):
    """The smoke sweep in a plain loop, killed (SIGKILL) after its second row, then resumed."""
    results = tmp_path_factory.mktemp("sweep") / "rows.csv"
    process = subprocess.Popen(_app("--no-ray", "--results", str(results)), cwd=ROOT)
    deadline = time.monotonic() + 600
    while len(read_rows(results)) < 2 and process.poll() is None:
        assert time.monotonic() < deadline, "the sweep made no progress"
        time.sleep(0.2)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    killed_at = len(read_rows(results))
    assert 2 <= killed_at < 4, "killed too late to test a resume"
    subprocess.run(_app("--no-ray", "--results", str(results)), cwd=ROOT, check=True)
    return killed_at, read_rows(results)


@pytest.mark.slow
def test_a_killed_sweep_resumes_with_no_duplicate_and_no_missing_row(resumed):
    _, rows = resumed
    keys = [r["key"] for r in rows]
    assert sorted(keys) == sorted(r.key for r in sweep_runs(load_sweep(SMOKE)))
    assert all(not r["error"] for r in rows)
    survived = {(r["direction"], float(r["impulse"])): r["survived"] for r in rows}
    assert survived[("forward", 2.0)] == "1"  # a small push is walked through


@pytest.mark.slow
def test_the_sweep_runs_on_a_local_ray_instance_with_the_same_rows(resumed, tmp_path):
    pytest.importorskip("ray")
    results = tmp_path / "rows.csv"
    subprocess.run(_app("--workers", "2", "--results", str(results)), cwd=ROOT, check=True)
    rows = read_rows(results)
    assert len(rows) == 4
    # the same floats give the same rows: Ray actors (runners reused in another order) and the
    # killed-and-resumed plain loop agree on every column but the wall time
    assert _deterministic(rows) == _deterministic(resumed[1])
    with open(results, newline="") as f:
        assert tuple(next(csv.reader(f))) == ROW_FIELDS


def test_maps_draw_the_boundary_below_the_first_fall(tmp_path):
    from drake_biped.analysis.sweep_maps import save_maps

    sweep = load_sweep(ROOT / "diagrams" / "sweeps" / "small.yaml")
    rows = []
    for spec in sweep_runs(sweep):
        limit = 3.0 if spec.phase < 0.5 else 6.0  # falls above 3 N s early, 6 N s late
        survived = int(spec.impulse <= limit)
        rows.append(
            {"key": spec.key, "controller": spec.controller, "error": ""}
            | {
                "direction": spec.direction,
                "impulse": spec.impulse,
                "phase": spec.phase,
                "survived": survived,
            }
        )
    table = save_maps(sweep, rows, tmp_path)
    assert "| zmp_separate | forward | 24 | " not in table  # 12 a direction
    line = next(li for li in table.splitlines() if li.startswith("| unified_qp | backward"))
    assert "| 12 | 7 |" in line and "| 3 N s | 0.1 |" in line
    assert (tmp_path / "map_unified_qp_backward.png").stat().st_size > 0
    assert (tmp_path / "boundaries.png").stat().st_size > 0


def test_a_phase_where_no_run_fell_gives_no_boundary_only_a_lower_bound(tmp_path):
    """A sweep stopped early has run only the small impulses at some phases: their all-survived
    columns bound the boundary from below only and are not the smallest boundary."""
    from drake_biped.analysis.sweep_maps import save_maps

    sweep = load_sweep(ROOT / "diagrams" / "sweeps" / "small.yaml")
    rows = []
    for spec in sweep_runs(sweep):
        if spec.phase > 0.5 and spec.impulse > 1.5:
            continue  # late phases: only 1.5 N s run so far, survived
        rows.append(
            {"key": spec.key, "controller": spec.controller, "error": ""}
            | {"direction": spec.direction, "impulse": spec.impulse, "phase": spec.phase}
            | {"survived": int(spec.impulse <= 3.0)}
        )
    table = save_maps(sweep, rows, tmp_path)
    line = next(li for li in table.splitlines() if li.startswith("| zmp_separate | forward"))
    assert line.endswith("| 3 N s | 0.1 |"), line  # not 1.5 N s at 0.7
    only_small = [r | {"survived": 1} for r in rows if r["impulse"] <= 1.5]
    line = next(
        li
        for li in save_maps(sweep, only_small, tmp_path).splitlines()
        if li.startswith("| zmp_separate | forward")
    )
    assert line.endswith("| > 1.5 N s (none fell) | all |"), line


def _same_rows(a: dict, b: dict) -> bool:
    """Every column but the wall time equal (NaN equal to NaN)."""
    same = lambda x, y: x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))  # noqa: E731
    return all(same(a[k], b[k]) for k in ROW_FIELDS if k != "wall_time")


@pytest.mark.slow
def test_a_run_from_the_checkpoint_gives_the_row_of_the_run_from_the_start():
    """A ZMP walker's run restored from the unpushed walk's checkpoints (2 ticks before the
    pushed single support, walked on to 2 ticks before an earlier push and on from there to
    2 ticks before this one) against the same run simulated from t = 0; again after another
    push from the same checkpoint (the runner reused)."""
    sweep = load_sweep(SMOKE)
    first, second = sweep_runs(sweep)[:2]
    earlier = dataclasses.replace(first, phase=0.1)
    scenario = ROOT / "diagrams" / "zmp_walking.yaml"
    settings = (TimeInStep(), 0, sweep.settle_time, sweep.fall_torso_angle)
    restored = SweepRunner(scenario, *settings, checkpoint=True)
    assert sorted(restored.built.loggers) == ["diagnostics", "state"]  # what _judge reads
    rows = [restored.run(spec) for spec in (earlier, first, second, first)]
    fresh = SweepRunner(scenario, *settings, checkpoint=False).run(first)
    assert not fresh["error"] and fresh["survived"] == 1 and fresh["push_time"] > 1.0
    assert _same_rows(rows[1], fresh) and _same_rows(rows[3], fresh)
    assert not _same_rows(rows[2], fresh)  # the other push: another row


@pytest.mark.slow
def test_the_human_controllers_sweep_on_ray_from_checkpoints_as_from_the_start(tmp_path):
    """The 2-run smoke sweep of the CLF-QP and the CLF-K-QP (rho = 0.21 s on step 1) on a local
    Ray instance: both walk through the push, and their rows (from checkpoints, in actors) are
    those of the same runs from t = 0 in this process."""
    pytest.importorskip("ray")
    results = tmp_path / "rows.csv"
    app = [sys.executable, str(ROOT / "apps" / "push_map.py"), "--sweep", str(SMOKE_HUMAN)]
    subprocess.run([*app, "--workers", "2", "--results", str(results)], cwd=ROOT, check=True)
    rows = {r["key"]: r for r in read_rows(results)}
    sweep = load_sweep(SMOKE_HUMAN)
    assert sorted(rows) == sorted(spec.key for spec in sweep_runs(sweep))
    for spec in sweep_runs(sweep):
        c = controller_of(sweep, spec.controller)
        runner = SweepRunner(
            ROOT / c.scenario, c.phase, 0, sweep.settle_time, sweep.fall_torso_angle, False
        )
        assert sorted(runner.built.loggers) == ["centroidal_momentum", "diagnostics", "state"]
        fresh = runner.run(spec)
        assert not fresh["error"] and fresh["survived"] == 1, fresh
        assert fresh["steps_after_push"] == 1  # the pushed step's own touchdown
        assert fresh["peak_angular_momentum"] > 0 and fresh["push_time"] > 0.5
        assert (results.parent / f"map_{spec.controller}_forward.png").stat().st_size > 0
        row = rows[spec.key]
        for field in ROW_FIELDS:
            if field not in ("wall_time", "error", "fall_reason", "controller", "direction", "key"):
                assert float(row[field]) == pytest.approx(fresh[field], rel=0, abs=0, nan_ok=True)
