"""Why a 1 mm forward offset of the controller's link COMs felled the separate planner's ZMP walk
when it re-planned from the plant's COM, and not the unified QP's (issue F; README, the faults
table's com_offset_1mm).

    nice -n 10 .venv/bin/python diagrams/studies/com_offset.py [--offsets 0 0.25 0.5 1 2]
        [--output results/studies/com_offset] [--table-only]

The reading to test: both ZMP controllers track the COM of their own (wrong) model, and the
unified QP also plans from it, while the separate planner re-planned every 0.1 s from the
plant's COM (its COM sensor read the true state with the plant's model; since issue H it reads
the measured state with the controller's model, as a robot's would). If the plan starts where
the plant's COM is and the QP then brings the model's COM, which sits ahead of the plant's by
the offset's effect e, onto the plan, the plant's COM ends e behind the plan; the next re-plan
starts there: the plan loses e every re-plan, a drift of e / (0.1 s) backwards that no
feedback corrects.

Per offset (the `faults:` block's com_offset_x, faults.py's 4-step walks: 20 s) three runs:

    separate       the shipped separate planner (re-plans from the model's COM: its COM
                   sensor on the controller's model)
    separate_true  the same with the planner fed the plant's true COM (a study-only switch: the
                   COM sensor on the model without its error; the state it reads is the true
                   one, as these runs have no sensor fault): the planner before issue H
    unified        the unified QP (plans and tracks the model's COM)

and per run: survived / fall, steps, distance, e (the model's COM x less the plant's, median over
the run), the QP's tracking error of COM x (the model's COM less the plan's, median), the plant's
COM x less the nominal (offset 0) run's at 1 s (the end of the initial double support, before the
first step) and the first time that gap exceeds 5 mm ("diverges"). Rows go to <output>/rows.jsonl
(a re-run skips rows there), the table is printed at the end.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from faults import shortened  # noqa: E402  (the 4-step walks of the fault table)

OUTPUT = ROOT / "results" / "studies" / "com_offset"
BASES = {
    "separate": ROOT / "diagrams" / "zmp_walking.yaml",
    "separate_true": ROOT / "diagrams" / "zmp_walking.yaml",
    "unified": ROOT / "diagrams" / "unified_qp.yaml",
}
STEPS = 4
DIVERGED = 0.005  # [m] the plant's COM x this far from the nominal run's: "diverged"
T_DS0 = 1.0  # the initial double support's end [s]


def scenario_for(run: str, offset_mm: float):
    from drake_biped.scenario import Faults, load_scenario, validate

    base = shortened(load_scenario(BASES[run]), STEPS)
    s = dataclasses.replace(
        base,
        name=f"{base.name}_{run}_com_offset_{offset_mm:g}mm",
        faults=Faults(com_offset_x=offset_mm * 1e-3),
    )
    return validate(s, f"{BASES[run].name} + com_offset_x {offset_mm:g} mm")


@contextlib.contextmanager
def planner_fed_true_com():
    """The diagram's COM sensor built with its plant's default parameters (the model file's: the
    simulation plant's, to the bit; tests/test_planner_com.py) instead of the controller's
    model error: the separate planner re-plans from the plant's true COM. Study only."""
    import drake_biped.diagram as diagram

    original = diagram.CenterOfMassSensor
    diagram.CenterOfMassSensor = lambda plant, plant_context=None: original(plant)
    try:
        yield
    finally:
        diagram.CenterOfMassSensor = original


def simulate_run(run: str, offset_mm: float):
    from drake_biped.run import simulate

    scenario = scenario_for(run, offset_mm)
    switch = planner_fed_true_com() if run == "separate_true" else None
    with switch or contextlib.nullcontext():
        simulation = simulate(scenario, progress=False)
    return scenario, simulation


def com_x(plant, context, q: np.ndarray) -> np.ndarray:
    out = np.empty(len(q))
    for k, qk in enumerate(q):
        plant.SetPositions(context, qk)
        out[k] = plant.CalcCenterOfMassPositionInWorld(context)[0]
    return out


def row_of(run: str, offset_mm: float, nominal_com: dict) -> dict:
    from drake_biped.analysis.judge import judge, run_geometry
    from drake_biped.control.robot_model import RobotModel
    from drake_biped.fault_injection import controller_robot

    scenario, simulation = simulate_run(run, offset_mm)
    log, result = simulation.log, simulation.run
    found, _ = judge(log, run_geometry(scenario))
    truth = RobotModel(scenario.model)
    model = controller_robot(scenario.model, scenario.faults) or truth
    plant_com = com_x(truth.plant, truth.context, log.q)
    model_com = com_x(model.plant, model.context, log.q)
    tracking = log.tracking()
    actual, desired, active = tracking["com_x"]
    row = {
        "run": run,
        "offset_mm": offset_mm,
        "survived": not result["fell"] and not result["stopped_early"],
        "fall_time": result["fall"]["time"] if result["fell"] else None,
        "steps": f"{found['steps_completed']}/{found['steps_scheduled']}",
        "distance_m": found["com_final_m"][0] - found["com_initial_m"][0],
        "e_mm": 1e3 * float(np.median(model_com - plant_com)),
        # the QP's COM x error (the model's COM less the plan's, where tracked) and the plant's
        "model_minus_plan_mm": 1e3 * float(np.median((actual - desired)[active]))
        if np.any(active)
        else math.nan,
        "plant_minus_plan_mm": 1e3 * float(np.median((plant_com - desired)[active]))
        if np.any(active)
        else math.nan,
        "t": log.t[::10].tolist(),
        "com": plant_com[::10].tolist(),
    }
    if nominal_com:
        t0, c0 = np.array(nominal_com["t"]), np.array(nominal_com["com"])
        n = min(len(t0), len(row["t"]))
        gap = np.array(row["com"][:n]) - c0[:n]
        k1 = int(np.searchsorted(t0[:n], T_DS0))
        row["gap_ds0_mm"] = 1e3 * float(gap[min(k1, n - 1)])
        out = np.flatnonzero(np.abs(gap) > DIVERGED)
        row["t_diverge"] = float(t0[out[0]]) if len(out) else None
    return row


def _mm(x: float) -> str:
    """(the unified QP does not track COM x: its plan starts at the model's COM every tick)"""
    return "-" if math.isnan(x) else f"{x:+.2f}"


def markdown(rows: list[dict]) -> str:
    lines = [
        "| run | offset [mm] | survived | steps | distance [m] | e = model - plant COM x [mm] | "
        "model - plan [mm] | plant - plan [mm] | plant COM vs nominal at 1 s [mm] | "
        "gap > 5 mm from [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        survived = "yes" if r["survived"] else f"no (fall at {r['fall_time']:.2f} s)"
        gap = r.get("gap_ds0_mm")
        t_div = r.get("t_diverge")
        lines.append(
            f"| {r['run']} | {r['offset_mm']:g} | {survived} | {r['steps']} | "
            f"{r['distance_m']:.3f} | {r['e_mm']:+.2f} | {_mm(r['model_minus_plan_mm'])} | "
            f"{_mm(r['plant_minus_plan_mm'])} | "
            f"{'-' if gap is None else f'{gap:+.1f}'} | "
            f"{'-' if t_div is None else f'{t_div:.2f}'} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--offsets", nargs="+", type=float, default=[0.0, 0.25, 0.5, 1.0, 2.0])
    parser.add_argument("--runs", nargs="+", choices=list(BASES), default=list(BASES))
    parser.add_argument("--output", type=Path, default=OUTPUT)
    parser.add_argument("--table-only", action="store_true")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    rows_file = args.output / "rows.jsonl"
    saved = {}
    if rows_file.is_file():
        for line in rows_file.read_text().splitlines():
            r = json.loads(line)
            saved[r["run"], r["offset_mm"]] = r
    # Offset 0 first: the nominal runs the gaps are measured against.
    offsets = sorted(set(args.offsets) | {0.0})
    if not args.table_only:
        for run in args.runs:
            for offset in offsets:
                if (run, offset) in saved or (run == "separate_true" and not offset):
                    continue  # (without an offset the switch changes nothing: separate's row)
                print(f"running {run} {offset:g} mm ...", file=sys.stderr, flush=True)
                nominal_run = "separate" if run == "separate_true" else run
                nominal = saved.get((nominal_run, 0.0), {}) if offset else {}
                saved[run, offset] = row_of(run, offset, nominal)
                with rows_file.open("a") as f:
                    f.write(json.dumps(saved[run, offset]) + "\n")
                print(markdown([saved[run, offset]]).splitlines()[-1], file=sys.stderr)
    wanted = [saved[r, o] for r in args.runs for o in offsets if (r, o) in saved]
    print(markdown(wanted))
    return 0


if __name__ == "__main__":
    sys.exit(main())
