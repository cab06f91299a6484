"""Optimizes a PHZD gait (eqs. 51-52) for one model, from a cold start at the human fit.

    python apps/optimize_gait.py [--model package://drake_biped/amber3_human.urdf] \
        [--design models/gaits/design_amber3_human.yaml] [--solver snopt|ipopt] \
        [--output models/gaits/amber3_human.yaml] [--figure docs/figures/gait_amber3_human.png]

Writes the gait (typed YAML, gait_file.Gait) when every constraint holds; otherwise prints the
violated constraints, worst first, and exits with status 1. The figure shows the ideal step
open loop: joint angles, inverse-dynamics torques, the stance sole's forces and CoP, the swing
foot's heel and toe heights.
"""

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from drake_biped.human_inspired.gait_figure import plot_step
from drake_biped.human_inspired.gait_file import GAITS_DIR, GaitDesignConfig, save_gait
from drake_biped.human_inspired.human_data import load_human_fit
from drake_biped.human_inspired.phzd import PhzdProblem, gait_from_result, optimize_staged


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="package://drake_biped/amber3_human.urdf")
    parser.add_argument("--design", help="GaitDesignConfig YAML (default: design_<model>.yaml)")
    parser.add_argument("--human-fit", help="default: models/gaits/human_fit_<model>.yaml")
    parser.add_argument("--solver", choices=("snopt", "ipopt"), help="overrides the design's")
    parser.add_argument("--output", help="gait YAML (default: models/gaits/<model>.yaml)")
    parser.add_argument("--figure", help="PNG of the ideal step (default: none)")
    args = parser.parse_args()
    stem = Path(args.model).stem
    design_path = Path(args.design or GAITS_DIR / f"design_{stem}.yaml")
    config = (
        yaml_load_typed(schema=GaitDesignConfig, filename=str(design_path))
        if design_path.is_file()
        else GaitDesignConfig()
    )
    if args.solver:
        config = dataclasses.replace(config, solver=args.solver)
    human_path = Path(args.human_fit or GAITS_DIR / f"human_fit_{stem}.yaml")
    problem = PhzdProblem(args.model, load_human_fit(human_path), config)
    start = time.monotonic()
    results = optimize_staged(problem, log=print)
    result = results[-1]
    print(f"{time.monotonic() - start:.0f} s in {len(results)} stage(s)")
    if not result.success:
        print(f"infeasible ({result.status}); violated constraints, worst first:")
        for name, amount in result.violated[:20]:
            print(f"  {name}: {amount:.3g}")
        sys.exit(1)
    gait = gait_from_result(
        problem, result, human_fit=str(human_path.relative_to(GAITS_DIR.parents[1]))
    )
    output = Path(args.output or GAITS_DIR / f"{stem}.yaml")
    save_gait(gait, output)
    print(
        f"{output}: v_hip {gait.v_hip:.3f} m/s, step {gait.step_length:.3f} m in "
        f"{gait.step_time:.3f} s, impact keeps {gait.hip_velocity_ratio:.2f} of v_hip; cost "
        f"{gait.cost:.4g}, largest residual {gait.max_constraint_residual:.2g}, PHZD residual "
        f"{gait.phzd_residual:.2g}"
    )
    profile = problem.step_profile(result.design, samples=201)
    fz = profile.wrench[:, 1]
    print(
        f"ideal step (201 phases): peak |u| {abs(profile.u).max():.1f} N m (limit "
        f"{problem.geometry.torque_limit.max():.1f}), stance F_z {fz.min() / problem.weight:.2f}"
        f"-{fz.max() / problem.weight:.2f} body weights, |F_x/F_z| <= "
        f"{abs(profile.wrench[:, 0] / fz).max():.2f}, CoP {100 * profile.cop.min():.1f} to "
        f"{100 * profile.cop.max():.1f} cm (sole -{100 * problem.geometry.heel:.1f} to "
        f"{100 * problem.geometry.toe:.1f}), swing heel up to "
        f"{100 * profile.swing_heel_z.max():.1f} cm"
    )
    if args.figure:
        plot_step(problem, result.design, args.figure)
        print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
