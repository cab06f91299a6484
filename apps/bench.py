"""Benchmarks: controller tick and QP solve times, real-time factors, MPC solve times.

    python apps/bench.py [--duration S] [--output DIR] [--skip-mpc]

Prints a table and writes bench.json. Timing lives here, never in tests.
"""

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from drake_biped.run import simulate
from drake_biped.scenario import load_scenario

SCENARIOS = ("diagrams/stand.yaml", "diagrams/zmp_walking.yaml")


def bench_scenarios(paths, duration: float, output: Path) -> list[dict]:
    rows = []
    for path in paths:
        scenario = load_scenario(path)
        for solver in ("clarabel", "osqp"):
            qp = dataclasses.replace(scenario.controller.qp, solver=solver)
            run = dataclasses.replace(
                scenario,
                duration=min(duration, scenario.duration),
                controller=dataclasses.replace(scenario.controller, qp=qp),
            )
            result = simulate(
                run, output / f"{scenario.name}_{solver}", progress=False, save_figures=False
            )
            s = result.summary
            rows.append(
                {
                    "scenario": scenario.name,
                    "solver": solver,
                    "sim_time_s": s["sim_time_s"],
                    "tick_median_us": s["tick_median_us"],
                    "tick_p99_us": s["tick_p99_us"],
                    "qp_solve_median_us": s["qp_solve_median_us"],
                    "qp_solve_p99_us": s["qp_solve_p99_us"],
                    "real_time_factor": s["real_time_factor"],
                    "qp_failures": s["qp_failures"],
                    "fell": s["fell"],
                }
            )
    return rows


def print_table(title: str, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(rows[0])
    print(f"\n{title}")
    print(" | ".join(keys))
    print(" | ".join("---" for _ in keys))
    for row in rows:
        print(" | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row.values()))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--output", type=Path, default=Path("results/bench"))
    parser.add_argument("--skip-mpc", action="store_true", help="skip the LIPM-MPC solve times")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    report = {"controllers": bench_scenarios(SCENARIOS, args.duration, args.output)}
    print_table("Controllers in the contact simulation", report["controllers"])
    if not args.skip_mpc:
        from drake_biped.bench_lipm import bench_lipm_mpc

        report["lipm_mpc"] = bench_lipm_mpc()
        print_table("LIPM-MPC solve times", report["lipm_mpc"])
    (args.output / "bench.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    print(f"\nwrote {args.output / 'bench.json'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
