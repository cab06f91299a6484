"""The figures of a saved record drawn by two versions of the figure code, A/B in one process:
how long each takes and how much the PNGs differ (figures.decimate's min/max runs).

    git show <commit>:drake_biped/analysis/figures.py > /tmp/figures_before.py
    git show <commit>:drake_biped/analysis/human_walking.py > /tmp/human_walking_before.py
    python diagrams/studies/figure_decimation.py RUN_DIR SCENARIO --before /tmp/figures_before.py
        [--human-before /tmp/human_walking_before.py] [--repeats 2] [--output DIR]

Times figures.save_all (the run's figures, with the record's kinematics computed once, as
save_record passes them; their own time printed apart) and, with --human-before, the
human-inspired figures (human_walking_figures) of the same record, alternating before and
after. Per PNG: the share of pixels that differ by more than 0.1 (of 1) in any channel and the
largest difference.
"""

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

import numpy as np

from drake_biped.analysis import figures, human_walking
from drake_biped.analysis.judge import run_geometry
from drake_biped.analysis.records import load_log, log_kinematics
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import load_task_gait


def _module(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _differences(a: Path, b: Path) -> dict:
    import matplotlib.image as mpimg

    out = {}
    for png in sorted(a.glob("*.png")):
        x, y = mpimg.imread(png), mpimg.imread(b / png.name)
        if x.shape != y.shape:
            out[png.name] = f"sizes differ {x.shape} {y.shape}"
            continue
        d = np.abs(x - y).max(axis=-1)
        out[png.name] = f"{100 * np.mean(d > 0.1):.2f} % of pixels, largest {d.max():.2f}"
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a saved run folder (log.npz)")
    parser.add_argument("scenario", type=Path, help="the scenario it ran")
    parser.add_argument("--before", type=Path, required=True, help="the earlier figures.py")
    parser.add_argument("--human-before", type=Path, help="the earlier human_walking.py")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--output", type=Path, default=Path("results/figure_decimation"))
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    log = load_log(args.run / "log.npz")
    start = time.perf_counter()
    geometry = run_geometry(scenario)
    kinematics = log_kinematics(geometry.plant, log.q)
    print(f"{len(log.t)} samples; kinematics (not timed below) {time.perf_counter() - start:.1f} s")
    versions = {"before": _module(args.before, "figures_before"), "after": figures}
    human = None
    if args.human_before is not None:
        gait = load_task_gait(scenario.task, scenario.model)
        record = human_walking.judge_human_walking(log, gait, {}, scenario.task.zmp_margin)
        human = {
            "before": _module(args.human_before, "human_walking_before"),
            "after": human_walking,
        }
    times = {key: [] for key in ("before", "after", "human before", "human after")}
    for _ in range(args.repeats):
        for name, module in versions.items():
            folder = args.output / name
            folder.mkdir(parents=True, exist_ok=True)
            start = time.perf_counter()
            module.save_all(scenario, log, folder, geometry, kinematics)
            times[name].append(time.perf_counter() - start)
            if human is not None:
                (folder / "human").mkdir(exist_ok=True)
                start = time.perf_counter()
                human[name].human_walking_figures(log, record, folder / "human")
                times[f"human {name}"].append(time.perf_counter() - start)
    for key, values in times.items():
        if values:
            print(f"{key}: " + " / ".join(f"{v:.1f}" for v in values) + " s")
    differences = _differences(args.output / "before", args.output / "after")
    if human is not None:
        human_diff = _differences(args.output / "before" / "human", args.output / "after" / "human")
        differences |= {f"human/{k}": v for k, v in human_diff.items()}
    print(json.dumps(differences, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
