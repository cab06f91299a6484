"""Runs per hour with a plain loop, 1 and 2 Ray workers, back to back on one sweep, and Ray's
per-run overhead (wall time per run minus the runs' own simulation wall time).

    python diagrams/sweeps/measure_parallel.py [--sweep diagrams/sweeps/smoke.yaml]

Each configuration runs the whole sweep into a fresh rows file (results/sweeps/parallel/).
The machine's load average is printed before and after: on a shared machine it is the context
of every number.
"""

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from drake_biped.analysis.sweep import load_sweep, read_rows  # noqa: E402
from drake_biped.analysis.sweep_exec import run_sweep  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", default=str(ROOT / "diagrams" / "sweeps" / "smoke.yaml"))
    args = parser.parse_args()
    sweep = load_sweep(args.sweep)
    out = ROOT / "results" / "sweeps" / "parallel"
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
    speedup = report["ray_2_workers"]["runs_per_hour"] / report["ray_1_worker"]["runs_per_hour"]
    report["speedup_2_over_1"] = round(speedup, 2)
    print(json.dumps(report, indent=1))
    (out / "report.json").write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
