"""Runs per hour with a plain loop, 1 and 2 Ray workers, back to back on one sweep, and Ray's
per-run overhead (wall time per run minus the runs' own simulation wall time); then two plain
loops at once in two processes (no Ray): what the machine's two cores give without any engine.

    python diagrams/sweeps/measure_parallel.py [--sweep diagrams/sweeps/smoke.yaml]

Each configuration runs the whole sweep into a fresh rows file (results/sweeps/parallel/).
The machine's load average is printed before and after: on a shared machine it is the context
of every number.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from drake_biped.analysis.sweep import load_sweep, read_rows  # noqa: E402
from drake_biped.analysis.sweep_exec import run_sweep  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", default=str(ROOT / "diagrams" / "sweeps" / "smoke.yaml"))
    parser.add_argument(
        "--output",
        type=Path,
        default=ROOT / "results" / "sweeps" / "parallel",
        help="the folder of the rows files and report.json (emptied first)",
    )
    args = parser.parse_args()
    sweep = load_sweep(args.sweep)
    out = args.output
    shutil.rmtree(out, ignore_errors=True)
    report = {"load_before": os.getloadavg()}
    for name, kwargs in (
        ("plain_loop", {"use_ray": False}),
        ("ray_1_worker", {"workers": 1}),
        ("ray_2_workers", {"workers": 2}),
    ):
        results = out / f"{name}.csv"
        stats = run_sweep(sweep, results, ROOT, progress=False, **kwargs)
        if kwargs.get("use_ray", True):
            import ray

            ray.shutdown()  # the next configuration starts its own instance
        rows = read_rows(results)
        in_runs = sum(float(r["wall_time"]) for r in rows)
        wall = stats["wall_time_s"]
        workers = max(stats["workers"], 1)
        report[name] = {
            "runs": len(rows),
            "wall_time_s": round(wall, 1),
            "runs_per_hour": round(3600 * len(rows) / wall, 1),
            "mean_run_wall_s": round(in_runs / len(rows), 2),
            # the time a worker spends per run outside its simulation (start, build, transfer)
            "overhead_per_run_s": round(wall * workers / len(rows) - in_runs / len(rows), 2),
            "load_after": os.getloadavg(),
        }
        print(name, json.dumps(report[name]), flush=True)
    report["two_plain_loops"] = _two_plain_loops(args.sweep, out)
    print("two_plain_loops", json.dumps(report["two_plain_loops"]), flush=True)
    speedup = report["ray_2_workers"]["runs_per_hour"] / report["ray_1_worker"]["runs_per_hour"]
    report["speedup_2_over_1"] = round(speedup, 2)
    both = report["two_plain_loops"]["runs_per_hour"] / report["plain_loop"]["runs_per_hour"]
    report["two_plain_loops_over_one"] = round(both, 2)
    print(json.dumps(report, indent=1))
    (out / "report.json").write_text(json.dumps(report, indent=1))


def _two_plain_loops(sweep_file: str, out: Path) -> dict:
    """The whole sweep twice at once, each in its own process as a plain loop (no Ray)."""
    files = [out / f"two_plain_loops_{i}.csv" for i in (1, 2)]
    command = [sys.executable, str(ROOT / "apps" / "push_map.py"), "--sweep", sweep_file]
    start = time.perf_counter()
    processes = [
        subprocess.Popen([*command, "--no-ray", "--results", str(f)], stdout=subprocess.DEVNULL)
        for f in files
    ]
    if any(p.wait() != 0 for p in processes):
        raise RuntimeError("a plain loop failed")
    wall = time.perf_counter() - start  # includes each process's start and diagram build
    rows = [row for f in files for row in read_rows(f)]
    return {
        "runs": len(rows),
        "wall_time_s": round(wall, 1),
        "runs_per_hour": round(3600 * len(rows) / wall, 1),
        "mean_run_wall_s": round(sum(float(r["wall_time"]) for r in rows) / len(rows), 2),
        "load_after": os.getloadavg(),
    }


if __name__ == "__main__":
    main()
