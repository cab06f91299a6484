"""Seconds per run with and without the checkpoint, per controller of a sweep, back to back.

    python diagrams/sweeps/measure_checkpoint.py [--sweep diagrams/sweeps/default.yaml]

For each controller, its first run of the sweep: from t = 0 (SweepRunner(checkpoint=False)),
then on a runner with checkpoints: that run (which also simulates the unpushed walk to the
checkpoint), its second run (the next push on the same step: from the checkpoint only) and the
first run again (its row must equal the row from t = 0). Wall and simulated seconds of each,
the machine's load average beside them (on a shared machine it is the context of every
number); results/sweeps/checkpoint/report.json.
"""

import argparse
import json
import math
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from drake_biped.analysis.sweep import (  # noqa: E402
    ROW_FIELDS,
    SweepRunner,
    load_sweep,
    own_settings,
    sweep_runs,
)


def _same(a: dict, b: dict) -> bool:
    def equal(x, y):
        return x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))

    return all(equal(a[k], b[k]) for k in ROW_FIELDS if k != "wall_time")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", default=str(ROOT / "diagrams" / "sweeps" / "default.yaml"))
    args = parser.parse_args()
    sweep = load_sweep(args.sweep)
    runs = sweep_runs(sweep)
    report = {"sweep": args.sweep, "load_before": os.getloadavg()}
    for c in sweep.controllers:
        mine = [r for r in runs if r.controller == c.name]
        first = mine[0]
        second = next(r for r in mine[1:] if r.step == first.step)
        _, _, after, settle = own_settings(sweep, c)
        settings = (ROOT / c.scenario, c.phase, after, settle, sweep.fall_torso_angle)
        fresh = SweepRunner(*settings, checkpoint=False).run(first)
        runner = SweepRunner(*settings, checkpoint=True)
        rows = [runner.run(spec) for spec in (first, second, first)]

        def cost(row):
            return {k: round(row[k], 2) for k in ("wall_time", "sim_time")} | {
                "survived": row["survived"],
                "error": row["error"],
            }

        report[c.name] = {
            "run": first.key,
            "from_t0": cost(fresh),
            "with_checkpoint_first_run": cost(rows[0]),
            "from_checkpoint_other_push": cost(rows[1]),
            "from_checkpoint_same_run": cost(rows[2]),
            "rows_equal": _same(fresh, rows[0]) and _same(fresh, rows[2]),
            "load_after": os.getloadavg(),
        }
        print(c.name, json.dumps(report[c.name]), flush=True)
    out = ROOT / "results" / "sweeps" / "checkpoint"
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
