"""Two saved records of one human-inspired scenario side by side (e.g. before and after a
change to the tick): the measures of analysis/human_walking.judge_human_walking (steps, speed,
limit cycle, slip, tilt, output RMS, ...) with the relative change of each, the torque chatter
of analysis/compare.py, and how far the runs' trajectories part (the largest |q| and |u|
difference and the first time a state differs beyond 1e-9).

    python diagrams/studies/compare_human_records.py SCENARIO.yaml BEFORE_DIR AFTER_DIR
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from drake_biped.analysis.compare import comparison_row, load_run
from drake_biped.analysis.human_walking import judge_human_walking
from drake_biped.analysis.records import load_log
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import load_task_gait

CHATTER = ("torque_rate_rms_Nm_per_s", "torque_chatter_rms_Nm", "torque_chatter_ss_Nm")


def _flat(summary: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in summary.items():
        if isinstance(value, dict):
            out |= _flat(value, f"{prefix}{key}.")
        elif isinstance(value, (int, float, bool)):
            out[prefix + key] = float(value)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", type=Path)
    parser.add_argument("runs", nargs=2, type=Path, help="BEFORE and AFTER run folders")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    gait = load_task_gait(scenario.task, scenario.model)
    logs, measures = [], []
    for folder in args.runs:
        log = load_log(folder / "log.npz")
        run = json.loads((folder / "summary.json").read_text())
        summary = judge_human_walking(log, gait, run, scenario.task.zmp_margin).summary
        row = comparison_row(load_run(folder, str(folder)))
        logs.append(log)
        measures.append(_flat(summary) | {k: float(row[k]) for k in CHATTER if k in row})
    before, after = measures
    print("| measure | before | after | relative change |\n|---|---|---|---|")
    for key in before:
        a, b = before[key], after.get(key, float("nan"))
        change = 0.0 if a == b else (b - a) / abs(a) if a != 0.0 else float("nan")
        print(f"| {key} | {a:.6g} | {b:.6g} | {change:+.2e} |")
    n = min(len(log.t) for log in logs)
    q = [log.q[:n] for log in logs]
    u = [log.u[:n] for log in logs]
    dq = np.abs(q[0] - q[1]).max(axis=1)
    apart = np.flatnonzero(dq > 1e-9)
    first = f"{logs[0].t[apart[0]]:.3f} s" if apart.size else "never"
    print(
        f"\nlargest |q| difference {dq.max():.3g}, |u| difference "
        f"{np.abs(u[0] - u[1]).max():.3g} N m; first |q| difference above 1e-9 at {first}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
