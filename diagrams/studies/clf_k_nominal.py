"""The nominal walks of the CLF-QP and the CLF-K-QP side by side (Table 2's "Norm" row): steps,
QP failures and the steady-state RMS of the centroidal angular momentum, the hip velocity and
the torso angle, in two readings (the error from the desired value, and the value itself).

    python diagrams/studies/clf_k_nominal.py [SCENARIO ...] [--output results/clf_k] [--reuse]
        [--duration S]

Default scenarios: diagrams/nominal_clf_qp.yaml and diagrams/nominal_clf_k_qp.yaml. Each run's
record goes to <output>/<name>/ (--reuse reads a record already there instead of simulating;
--duration shortens the walks, for a first look at a gain).
The window is the steady state, from touchdown SETTLE_STEPS (5) to the end of the log. The
desired values: the hip velocity's v_hip, the torso's CWF target (the tracked outputs' log),
and for the momentum R, the ideal state's (ports centroidal_momentum, desired_momentum).
The chapter (Table 2, "Norm"): CLF-K-QP 3.496 N m s / 0.064 m/s / 0.004 rad, CLF-QP 5.225 /
0.075 / 0.005; it does not say which reading.
"""

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from drake_biped import cli
from drake_biped.analysis.human_walking import SETTLE_STEPS
from drake_biped.analysis.records import load_log
from drake_biped.run import run_scenario
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import WALKING_STATE

DIAGRAMS = Path(__file__).resolve().parents[1]
DEFAULT = (DIAGRAMS / "nominal_clf_qp.yaml", DIAGRAMS / "nominal_clf_k_qp.yaml")
CHAPTER = {"nominal_clf_qp": (5.225, 0.075, 0.005), "nominal_clf_k_qp": (3.496, 0.064, 0.004)}


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def measures(log) -> dict:
    """Steps and the steady-state RMS of (momentum, hip velocity, torso), error and value."""
    steps = log.extra["walking_state"][:, WALKING_STATE.index("steps")]
    touchdowns = np.flatnonzero(np.diff(steps) > 0) + 1
    start = touchdowns[SETTLE_STEPS - 1] if len(touchdowns) >= SETTLE_STEPS else len(steps)
    window = slice(start, None)
    k = log.extra["centroidal_momentum"][window, 0]
    R = log.extra["desired_momentum"][window, 0]
    tracking = log.tracking()
    hip_a, hip_d, _ = (x[window] for x in tracking["hip_velocity"])
    torso_a, torso_d, _ = (x[window] for x in tracking["torso"])
    return {
        "steps": int(steps[-1]),
        "window_s": float(log.t[-1] - log.t[start]) if start < len(steps) else 0.0,
        "error": (rms(k - R), rms(hip_a - hip_d), rms(torso_a - torso_d)),
        "value": (rms(k), rms(hip_a), rms(torso_a)),
        # how far the CLF-K row was relaxed: the 99th percentile of delta_2 [(N m s)^2/s]
        "relaxed": float(np.percentile(log.extra["momentum_clf"][window, 1], 99)),
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenarios", nargs="*", type=Path, default=list(DEFAULT))
    parser.add_argument("--output", type=Path, default=Path("results/clf_k"))
    parser.add_argument("--reuse", action="store_true", help="read existing records")
    parser.add_argument("--duration", type=cli.positive_float, help="override the duration [s]")
    args = parser.parse_args(argv)
    print(
        "| scenario | steps | fell | QP failures | window [s] | RMS error k - R [N m s] | "
        "hip velocity [m/s] | torso [rad] | RMS value k | hip velocity | torso | "
        "delta_2 p99 | tick median [us] | chapter |"
    )
    print("|---" * 14 + "|")
    for path in args.scenarios:
        scenario = load_scenario(path)
        folder = args.output / scenario.name
        if args.duration is not None:
            scenario = dataclasses.replace(scenario, duration=args.duration)
        if not (args.reuse and (folder / "log.npz").is_file()):
            run_scenario(scenario, folder, progress=False, save_figures=False)
        summary = json.loads((folder / "summary.json").read_text())
        m = measures(load_log(folder / "log.npz"))
        e, v = m["error"], m["value"]
        chapter = " / ".join(str(x) for x in CHAPTER.get(scenario.name, ())) or "-"
        print(
            f"| {scenario.name} | {m['steps']} | {summary['fell']} | {summary['qp_failures']} | "
            f"{m['window_s']:.2f} | {e[0]:.3f} | {e[1]:.4f} | {e[2]:.4f} | {v[0]:.3f} | "
            f"{v[1]:.4f} | {v[2]:.4f} | {m['relaxed']:.2g} | {summary['tick_median_us']:.0f} | "
            f"{chapter} |"
        )


if __name__ == "__main__":
    sys.exit(cli.run(main, sys.argv[1:]))
