"""The largest push each controller survives at the chapter's phase (issue 11): bisection over
the force of the scenario's 0.05 s push, to 5 %, against the chapter's 35 N s.

    nice -n 10 python diagrams/studies/push_bisection.py [SCENARIO ...] [--tau TAU]
        [--tolerance 0.05] [--steps-after 4] [--start 700] [--output results/push_bisection]

Defaults: diagrams/push_clf_qp.yaml and diagrams/push_clf_k_qp.yaml (700 N x 0.05 s at the
torso's COM, rho = 0.21 s on step 5). --tau replaces the trigger's phase (the normalized
reading of rho: --tau 0.1154, 0.21 of the gait's 0.5496 s step). A trial runs from the start
and ends 4 steps after the pushed one or at a fall (drake_biped/analysis/push_bisection.py:
hip below metrics.fall_hip_height, a contact off the soles, torso pitch beyond 45 deg, or not
walking on within 6 s of the push). Writes OUTPUT/<scenario>[_tau<TAU>].json (every trial)
and prints one markdown row per scenario.
"""

import dataclasses
import json
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis.push_bisection import PushTrials, bisect_force
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
CHAPTER_IMPULSE = 35.0  # [N s]: 700 N x 0.05 s
DEFAULTS = [ROOT / "diagrams" / "push_clf_qp.yaml", ROOT / "diagrams" / "push_clf_k_qp.yaml"]


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", type=Path, nargs="*", default=DEFAULTS)
    parser.add_argument("--tau", type=float, help="the trigger's phase instead of the scenario's")
    parser.add_argument("--tolerance", type=cli.positive_float, default=0.05)
    parser.add_argument("--steps-after", type=int, default=4)
    parser.add_argument("--start", type=cli.positive_float, default=700.0, help="first force [N]")
    parser.add_argument("--output", type=Path, default=ROOT / "results" / "push_bisection")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    print("| scenario | tau [s] | survived [N s] | fell [N s] | x 35 N s | trials | monotone |")
    print("|---|---|---|---|---|---|---|")
    for path in args.scenarios:
        scenario = load_scenario(path)
        if args.tau is not None:
            trigger = dataclasses.replace(scenario.push.trigger, tau=args.tau)
            scenario = dataclasses.replace(
                scenario, push=dataclasses.replace(scenario.push, trigger=trigger)
            )
        trials = PushTrials(scenario, steps_after=args.steps_after)
        found = bisect_force(trials.run, args.start, args.tolerance)
        d = scenario.push.duration
        name = scenario.name + ("" if args.tau is None else f"_tau{args.tau:g}")
        record = {
            "scenario": str(path),
            "angular_momentum": repr(getattr(scenario.task, "angular_momentum", None)),
            "tau": trials.tau,
            "step": trials.step,
            "duration": d,
            "tolerance": args.tolerance,
            "steps_after": args.steps_after,
            "survived_force": found["survived"],
            "fell_force": found["fell"],
            "monotone": found["monotone"],
            "trials": [dataclasses.asdict(t) for t in found["trials"]],
        }
        (args.output / f"{name}.json").write_text(json.dumps(record, indent=1))
        lo, hi = found["survived"] * d, found["fell"] * d
        print(
            f"| {name} | {trials.tau:g} | {lo:.1f} | {hi:.1f} | {lo / CHAPTER_IMPULSE:.2f} | "
            f"{len(found['trials'])} | {found['monotone']} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
