"""Push-robustness sweeps: the sweep file, the rows file, a killed sweep resumed, Ray."""

import csv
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
    RowWriter,
    SweepRunner,
    TimeInStep,
    load_sweep,
    pending_runs,
    read_rows,
    sweep_runs,
)

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "diagrams" / "sweeps" / "smoke.yaml"


def test_sweep_files_load_and_expand_to_distinct_runs():
    for path in sorted((ROOT / "diagrams" / "sweeps").glob("*.yaml")):
        sweep = load_sweep(path)
        runs = sweep_runs(sweep)
        assert len({r.key for r in runs}) == len(runs), path
    smoke = sweep_runs(load_sweep(SMOKE))
    assert len(smoke) == 4
    assert {r.force for r in smoke} == {20.0, 60.0, -20.0, -60.0}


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
