"""Checks that two versions of the code give the same walks: every figure within 1 %.

python apps/compare_versions.py OLD_RESULTS NEW_RESULTS [--scenarios stand zmp_walking ...]
    [--rtol 0.01]

OLD_RESULTS, NEW_RESULTS: folders holding one run folder per scenario (apps/simulate.py
--output OLD_RESULTS/<scenario>), written by the two versions. Compares what the plant did
(standing drift, steps, distance, ZMP excursion, slip, stance pitch), the output RMS errors,
the torque chatter (all ticks, single and double support, from log.npz's torques and modes)
and the QP failures. Reads only keys both log formats share, so an older version's runs
compare too. Prints one table per scenario; exits 1 if any figure differs by more than rtol.
"""

import json
import sys
from pathlib import Path

import numpy as np

from drake_biped import cli
from drake_biped.analysis.compare import steady_samples, torque_chatter_rms

SCENARIOS = ("stand", "zmp_walking", "unified_qp", "unified_qp_terminal")
METRICS = (  # (key in summary["metrics"], label)
    ("com_drift_max_m", "standing drift max [m]"),
    ("com_drift_final_m", "standing drift final [m]"),
    ("steps_completed", "steps completed"),
    ("distance_walked_m", "distance walked [m]"),
    ("zmp_excursion_max_m", "ZMP excursion max [m]"),
    ("stance_slip_max_m", "stance slip max [m]"),
    ("stance_sole_pitch_max_rad", "stance sole pitch max [rad]"),
)


def figures(folder: Path) -> dict[str, float]:
    """The compared figures of one run folder."""
    summary = json.loads((folder / "summary.json").read_text())
    m = summary["metrics"]
    out = {label: float(m[key]) for key, label in METRICS if key in m}
    for name, value in sorted(m.get("output_rms", {}).items()):
        out[f"RMS {name}"] = float(value)
    with np.load(folder / "log.npz") as log:
        t, u = log["t"][1:], log["u"][1:]  # the first tick includes initialization
        names = [str(n) for n in log["diagnostics_names"]]
        mode = log["diagnostics"][1:, names.index("mode")]
    steady, single = steady_samples(t, mode), mode != 0
    out["chatter, all ticks [N m]"] = torque_chatter_rms(t, u)
    out["chatter, single support [N m]"] = torque_chatter_rms(t, u, where=single & steady)
    out["chatter, double support [N m]"] = torque_chatter_rms(t, u, where=~single & steady)
    out["QP failures"] = float(summary["qp_failures"])
    out["fell"] = float(summary["fell"])
    return {k: v for k, v in out.items() if v is not None}


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    parser.add_argument("--rtol", type=float, default=0.01)
    args = parser.parse_args(argv)
    ok = True
    for name in args.scenarios:
        old, new = figures(args.old / name), figures(args.new / name)
        print(f"\n### {name}\n\n| figure | old | new | relative difference |\n|---|---|---|---|")
        for key in old:
            a, b = old[key], new.get(key, float("nan"))
            largest = max(abs(a), abs(b))
            rel = abs(a - b) / largest if largest > 0 else 0.0
            bad = not rel <= args.rtol
            ok &= not bad
            print(f"| {key} | {a:.6g} | {b:.6g} | {100 * rel:.3f} %{' (DIFFERS)' if bad else ''} |")
    print(f"\n{'All figures agree' if ok else 'Some figures differ'} (rtol {args.rtol:g}).")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(cli.run(main))
