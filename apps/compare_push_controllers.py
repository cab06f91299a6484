"""The chapter's push comparison: CLF-QP and CLF-K-QP, nominal and pushed (Table 2, Figs. 5-6).

    python apps/compare_push_controllers.py [--clf-qp diagrams/push_clf_qp.yaml]
        [--clf-k-qp diagrams/push_clf_k_qp.yaml] [--output results/push_compare] [--reuse]
        [--duration S]

Each pushed scenario and its nominal twin (the same scenario without the push) run into
OUTPUT/<scenario name>/ (--reuse reads those records instead); OUTPUT gets table2.md (Table 2,
ours beside the chapter's, both readings and windows), table2.csv, report.json (the push as
triggered, falls, steps after the push, QP failures, the chapter's three claims) and
fig5_outputs.png, fig6_push.png (drake_biped/analysis/push_compare.py). Exit status 1 when a
pushed run fell or walked fewer than 10 steps after the push.
"""

import dataclasses
import json
import sys
from pathlib import Path

from drake_biped import cli
from drake_biped.analysis.push_compare import compare_push_controllers
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clf-qp", type=Path, default=ROOT / "diagrams" / "push_clf_qp.yaml")
    parser.add_argument("--clf-k-qp", type=Path, default=ROOT / "diagrams" / "push_clf_k_qp.yaml")
    parser.add_argument("--output", type=Path, default=ROOT / "results" / "push_compare")
    parser.add_argument("--reuse", action="store_true", help="read the saved runs")
    parser.add_argument("--duration", type=cli.positive_float, help="override [s] (tests)")
    args = parser.parse_args(argv)
    scenarios = {}
    for controller, path in (("CLF-K-QP", args.clf_k_qp), ("CLF-QP", args.clf_qp)):
        scenario = load_scenario(path)
        if args.duration is not None:
            scenario = dataclasses.replace(scenario, duration=args.duration)
        scenarios[controller] = scenario
    report = compare_push_controllers(scenarios, args.output, args.reuse)
    print((args.output / "table2.md").read_text())
    shown = ("checks", "claims", "saturation", "peaks")
    print(json.dumps({key: report[key] for key in shown}, indent=1))
    ok = all(c["survived_10_steps"] for c in report["checks"].values())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(cli.run(main))
