"""Optimizes a PHZD gait (eqs. 51-52) for one model, from a cold start at the human fit.

    python apps/optimize_gait.py [--model package://drake_biped/amber3_human.urdf] \
        [--design models/gaits/design_amber3_human.yaml] [--solver snopt|ipopt] \
        [--output models/gaits/amber3_human.yaml] [--figure docs/figures/gait_amber3_human.png]
    python apps/optimize_gait.py --check models/gaits/amber3_human.yaml [--figure ...]
    python apps/optimize_gait.py --perturb-start 1e-9 --seed 1 --output /tmp/gait.yaml [...]

Writes the gait (typed YAML, gait_file.Gait) when every constraint holds; otherwise prints the
violated constraints, worst first, and exits with status 1. `--check` re-evaluates a committed
gait (residuals, the ideal step) without optimizing. The figure shows the ideal step open
loop: joint angles, inverse-dynamics torques, the stance sole's forces and CoP, the swing
foot's heel and toe heights. The report ends with the step the zero dynamics take when the
hip, slowed by the impact, is driven back to v_hip with the stance CoP kept inside the sole
(phzd.PhzdProblem.sole_limited_walk): the speed a controller with the same sole bounds can
reach (set A's first gait: -27 %, walked -28 %). `--perturb-start REL` scales each variable
of the cold start by 1 + REL N(0, 1) (seeded) and prints how far the result lands from the
committed gait: how sensitive the solvers' path is.
"""

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from drake_biped import cli
from drake_biped.human_inspired.cwf import cwf
from drake_biped.human_inspired.gait_figure import plot_step
from drake_biped.human_inspired.gait_file import (
    GAITS_DIR,
    GaitDesignConfig,
    load_gait,
    save_gait,
)
from drake_biped.human_inspired.human_data import load_human_fit
from drake_biped.human_inspired.outputs import OUTPUT_NAMES
from drake_biped.human_inspired.phzd import (
    NUM_ALPHA,
    GaitDesign,
    PhzdProblem,
    design_of,
    gait_from_result,
    optimize_staged,
)

REPO = GAITS_DIR.parents[1]


def report(problem: PhzdProblem, design: GaitDesign, figure: str | None) -> None:
    z = design.pack()
    impact = problem.impact(design)
    print(
        f"v_hip {design.v_hip:.3f} m/s, step {impact.step_length:.3f} m in "
        f"{design.step_time:.3f} s, impact keeps {impact.hip_velocity_ratio:.2f} of v_hip; "
        f"cost {problem.cost(z):.4g}, largest residual {problem.residuals(z).max():.2g}, "
        f"PHZD residual {problem.phzd_residual(z):.2g}"
    )
    profile = problem.step_profile(design, samples=201)
    g, fz = problem.geometry, profile.wrench[:, 1]
    print(
        f"ideal step (201 phases): peak |u| {abs(profile.u).max():.1f} N m (limit "
        f"{g.torque_limit.max():.1f}), stance F_z {fz.min() / problem.weight:.2f}-"
        f"{fz.max() / problem.weight:.2f} body weights, |F_x/F_z| <= "
        f"{abs(profile.wrench[:, 0] / fz).max():.2f}, CoP {100 * profile.cop.min():.1f} to "
        f"{100 * profile.cop.max():.1f} cm (sole -{100 * g.heel:.1f} to {100 * g.toe:.1f}), "
        f"swing heel up to {100 * profile.swing_heel_z.max():.1f} cm"
    )
    walk = problem.sole_limited_walk(design, problem.config.cop_margin)
    print(
        f"zero dynamics, hip driven back to v_hip with the CoP within the sole less "
        f"{100 * problem.config.cop_margin:.0f} cm: step {walk.step_time:.3f} s, speed "
        f"{100 * walk.speed_error:+.1f} % of v_hip, hip down to {walk.lowest_ratio:.2f} v_hip"
    )
    if figure:
        plot_step(problem, design, figure)
        print(f"figure: {figure}")


def check(path: str, figure: str | None) -> None:
    gait = load_gait(path)
    gait = load_gait(path, gait.model)  # the model must still be the one it was made for
    problem = PhzdProblem(gait.model, load_human_fit(REPO / gait.human_fit), gait.design)
    problem.min_hip_velocity_ratio = gait.design.min_hip_velocity_ratio[-1]
    print(f"{path} ({gait.model}, {gait.solver}: {gait.solver_status}):")
    report(problem, design_of(gait), figure)


def main() -> None:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="package://drake_biped/amber3_human.urdf")
    parser.add_argument("--design", help="GaitDesignConfig YAML (default: design_<model>.yaml)")
    parser.add_argument("--human-fit", help="default: models/gaits/human_fit_<model>.yaml")
    parser.add_argument("--solver", choices=("snopt", "ipopt"), help="overrides the design's")
    parser.add_argument("--output", help="gait YAML (default: models/gaits/<model>.yaml)")
    parser.add_argument("--figure", help="PNG of the ideal step (default: none)")
    parser.add_argument("--check", metavar="GAIT", help="re-evaluate a gait file, no solve")
    parser.add_argument("--perturb-start", type=float, default=0.0, metavar="REL")
    parser.add_argument("--seed", type=int, default=1, help="of --perturb-start")
    args = parser.parse_args()
    if args.check:
        check(args.check, args.figure)
        return
    stem = Path(args.model).stem
    design_path = Path(args.design or GAITS_DIR / f"design_{stem}.yaml")
    config = (
        yaml_load_typed(schema=GaitDesignConfig, filename=str(design_path))
        if design_path.is_file()
        else GaitDesignConfig()
    )
    if args.solver:
        config = dataclasses.replace(config, solver=args.solver)
    human_path = Path(args.human_fit or GAITS_DIR / f"human_fit_{stem}.yaml").resolve()
    problem = PhzdProblem(args.model, load_human_fit(human_path), config)
    start = None
    if args.perturb_start:
        z = problem.initial_guess().pack()
        noise = np.random.default_rng(args.seed).standard_normal(z.size)
        start = GaitDesign.unpack(z * (1.0 + args.perturb_start * noise))
    began = time.monotonic()
    results = optimize_staged(problem, log=print, start=start)
    result = results[-1]
    print(f"{time.monotonic() - began:.0f} s in {len(results)} stage(s)")
    if not result.success:
        print(f"infeasible ({result.status}); violated constraints, worst first:")
        for name, amount in result.violated[:20]:
            print(f"  {name}: {amount:.3g}")
        sys.exit(1)
    gait = gait_from_result(problem, result, human_fit=str(human_path.relative_to(REPO)))
    output = Path(args.output or GAITS_DIR / f"{stem}.yaml")
    save_gait(gait, output)
    print(f"{output}:", end=" ")
    report(problem, result.design, args.figure)
    committed = GAITS_DIR / f"{stem}.yaml"
    if output.resolve() != committed.resolve() and committed.is_file():
        compare(problem, result.design, design_of(load_gait(committed)))


def compare(problem: PhzdProblem, design: GaitDesign, committed: GaitDesign) -> None:
    """How far a re-run lands from the committed gait: parameters, outputs, cost."""
    diff = np.abs(design.pack() - committed.pack())
    s = np.linspace(0.0, 1.0, 201)[:, None]
    outputs = cwf(design.alpha, design.step_time * s) - cwf(
        committed.alpha, committed.step_time * s
    )
    worst = int(np.argmax(diff[:NUM_ALPHA]))
    print(
        f"vs committed: alpha up to {diff[:NUM_ALPHA].max():.2g} "
        f"({OUTPUT_NAMES[worst // 5]} alpha{worst % 5 + 1}), v_hip/T/p_hip+ up to "
        f"{diff[NUM_ALPHA:].max():.2g}, desired outputs up to {np.abs(outputs).max():.2g} rad "
        f"(201 phases), cost {problem.cost(design.pack()) - problem.cost(committed.pack()):.2g}"
    )


if __name__ == "__main__":
    sys.exit(cli.run(main))
