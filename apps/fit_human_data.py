"""Fits one CWF (eq. 49) per human-inspired output to Winter's normal gait.

    python apps/fit_human_data.py --data ../shared/reference/human_gait/winter_normal_gait.csv \
        [--model package://drake_biped/amber3_human.urdf] [--output models/gaits/human_fit_...]

Writes the fitted parameters (source named, fit RMS per output) to a YAML file; the data file
itself stays where it is.
"""

import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.human_data import (
    WINTER_SOURCE,
    fit_human_data,
    load_winter_csv,
    save_human_fit,
)
from drake_biped.plant import MODELS_DIR


def main() -> None:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="Winter's normal gait CSV")
    parser.add_argument("--model", default="package://drake_biped/amber3_human.urdf")
    parser.add_argument("--output", help="YAML file (default models/gaits/human_fit_<model>.yaml)")
    args = parser.parse_args()
    geometry = read_geometry(args.model)
    fit = fit_human_data(load_winter_csv(args.data), geometry, WINTER_SOURCE)
    output = Path(args.output or MODELS_DIR / "gaits" / f"human_fit_{Path(args.model).stem}.yaml")
    save_human_fit(fit, output)
    print(f"{output}: v_hip {fit.v_hip:.3f} m/s (R^2 {fit.hip_fit_r2:.3f}),", end=" ")
    print(f"step {fit.step_time:.3f} s")
    for name, rms, fitted in zip(fit.output_names, fit.rms, fit.fitted, strict=True):
        print(f"  {name:12s} RMS {1000 * rms:6.1f} mrad" + ("" if fitted else "  (no data)"))


if __name__ == "__main__":
    sys.exit(cli.run(main))
