"""The fault table (issue 14): every fault of scenario.Faults on every walking controller.

    nice -n 10 python diagrams/studies/faults.py [--controllers zmp unified clf clf_k]
        [--faults none torso_plus ...] [--zmp-steps 4] [--seed 0] [--output results/faults]
        [--com-velocity-filter TAU [--low-pass]] [--table-only]

One scenario per (controller, fault): the controller's base scenario (BASES) with its
`faults:` block set to the fault's (FAULTS), the ZMP walks cut to --zmp-steps steps (the
scenario's own 10 with --zmp-steps 10; the schedule, and so the run, is the same up to the
shorter walk's last 3 s, the MPC's horizon; 4 steps: 20 s) and the human-inspired walks to
8 s (about 13 steps); each is validated like a loaded file (scenario.validate) and run one after the
other. Each run's row goes to <output>/rows.jsonl as it finishes (a re-run skips the rows
there: an interrupted study resumes) and the markdown table is printed at the end.

Columns: survived (no fall over the whole duration), steps (landed footsteps of the schedule
for a ZMP walk, touchdowns for the human-inspired walks), QP failures held (the controller's
num_failures: solver failures, injected ones and NaN ticks, each held; in parentheses the
ticks the faults made fail, from the same seeded draws), distance walked by the
COM, the largest stance-sole slip, and each family's own measure: the largest ZMP excursion
out of the support polygon (ZMP walks) or the steady-state speed against the gait's v_hip
(human-inspired walks, after the first 5 steps).

--com-velocity-filter TAU: the separate planner re-plans from the COM velocity filtered at the
control tick (task.planner.com_velocity_time_constant = TAU [s]; the LIPM observer, or with
--low-pass a plain first-order low-pass: com_velocity_predict false), updated every control
tick or every --com-velocity-period P [s]; the other controllers are unchanged.
"""

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from drake_biped import cli
from drake_biped.analysis.human_walking import judge_human_walking
from drake_biped.analysis.judge import judge, run_geometry, summarize
from drake_biped.fault_injection import InjectedSolveFailures
from drake_biped.plant import make_control_plant, robot_indices
from drake_biped.run import simulate
from drake_biped.scenario import Faults, load_scenario, validate
from drake_biped.systems.sensor_faults import make_sensor_faults
from drake_biped.tasks.human_walking import load_task_gait

ROOT = Path(__file__).resolve().parents[2]
DIAGRAMS = ROOT / "diagrams"

# controller -> (label, base scenario, the walk's duration [s] (None: a ZMP walk, its steps
# cut), the NaN tick's time [s])
BASES = {
    "zmp": ("ZMP, separate planner", DIAGRAMS / "zmp_walking.yaml", None, 5.0),
    "unified": ("ZMP, unified QP", DIAGRAMS / "unified_qp.yaml", None, 5.0),
    "clf": ("human-inspired CLF-QP", DIAGRAMS / "human_walking.yaml", 8.0, 3.0),
    "clf_k": ("human-inspired CLF-K-QP", DIAGRAMS / "nominal_clf_k_qp.yaml", 8.0, 3.0),
}
NAN_ONCE = "nan_once"
# fault -> (label, the faults block; NAN_ONCE gets the controller's NaN time)
FAULTS = {
    "none": ("none", {}),
    "torso_plus": ("controller's torso mass +10 %", {"torso_mass_error": 0.1}),
    "torso_minus": ("controller's torso mass -10 %", {"torso_mass_error": -0.1}),
    "com_offset": ("controller's link COMs 1 cm forward", {"com_offset_x": 0.01}),
    "noise": ("joint-velocity noise 0.05 rad/s", {"velocity_noise": 0.05}),
    "delay": ("sensor delay 1 tick", {"delay_ticks": 1}),
    "friction": ("ground friction 0.5 (plant; QP keeps 0.7)", {"ground_friction": 0.5}),
    "qp_fail": ("QP fails on 1 % of ticks", {"qp_failure_rate": 0.01}),
    NAN_ONCE: ("NaN in the measured state once", {}),
    "nan_rate": ("NaN in the measured state on 1 % of ticks", {"nan_rate": 0.01}),
    # Smaller model errors (not in the default table: --faults torso_plus_1 ...), to find how
    # much a controller tolerates.
    "torso_plus_1": ("controller's torso mass +1 %", {"torso_mass_error": 0.01}),
    "torso_minus_1": ("controller's torso mass -1 %", {"torso_mass_error": -0.01}),
    "torso_plus_3": ("controller's torso mass +3 %", {"torso_mass_error": 0.03}),
    "torso_minus_3": ("controller's torso mass -3 %", {"torso_mass_error": -0.03}),
    "com_offset_1mm": ("controller's link COMs 1 mm forward", {"com_offset_x": 0.001}),
    "com_offset_3mm": ("controller's link COMs 3 mm forward", {"com_offset_x": 0.003}),
}
DEFAULT_FAULTS = list(FAULTS)[: list(FAULTS).index("nan_rate") + 1]


def shortened(scenario, zmp_steps: int):
    """A ZMP walk of `zmp_steps` steps: the same schedule, as long after its end as the
    scenario's own."""
    gait = scenario.task.gait
    duration = scenario.duration - (gait.num_steps - zmp_steps) * (gait.t_ss + gait.t_ds)
    gait = dataclasses.replace(gait, num_steps=zmp_steps)
    return dataclasses.replace(
        scenario, task=dataclasses.replace(scenario.task, gait=gait), duration=duration
    )


def fault_scenario(
    controller: str,
    fault: str,
    zmp_steps: int = 4,
    seed: int = 0,
    velocity_filter: float | None = None,
    predict: bool = True,
    filter_period: float | None = None,
):
    _, path, duration, nan_time = BASES[controller]
    base = load_scenario(path)
    if velocity_filter is not None and hasattr(base.task, "planner"):  # the separate planner
        planner = dataclasses.replace(
            base.task.planner,
            com_velocity_time_constant=velocity_filter,
            com_velocity_predict=predict,
            com_velocity_period=filter_period,
        )
        base = dataclasses.replace(base, task=dataclasses.replace(base.task, planner=planner))
    options = dict(FAULTS[fault][1], seed=seed)
    if fault == NAN_ONCE:
        options["nan_times"] = [nan_time]
    if duration is None:  # a ZMP walk
        base = shortened(base, zmp_steps)
    else:
        base = dataclasses.replace(base, duration=duration)
    scenario = dataclasses.replace(base, name=f"{base.name}_{fault}", faults=Faults(**options))
    return validate(scenario, f"{path.name} + faults {options}")


def injected_count(scenario, log) -> int:
    """The ticks the faults made fail (a NaN tick, else a drawn failed solve), over the ticks
    the log shows (sample i holds the tick at t[i - 1]; t = 0 ticks twice: initialization)."""
    faults, period = scenario.faults, scenario.controller.period
    sensor = make_sensor_faults(faults, robot_indices(make_control_plant(scenario.model)), period)
    solves = InjectedSolveFailures(faults.seed, faults.qp_failure_rate, period)
    context = sensor.CreateDefaultContext()
    sensor.get_input_port(0).FixValue(context, np.zeros(sensor.get_input_port(0).size()))
    count = 0
    for t in [0.0, *log.t[:-1]]:
        context.SetTime(t)
        nan = not np.isfinite(sensor.GetOutputPort("measured_state").Eval(context)).all()
        count += nan or solves.fails(t)
    return count


def run_row(controller: str, fault: str, zmp_steps: int = 4, seed: int = 0, **planner) -> dict:
    scenario = fault_scenario(controller, fault, zmp_steps, seed, **planner)
    simulation = simulate(scenario, progress=False)
    log, run = simulation.log, simulation.run
    found, _ = judge(log, run_geometry(scenario))
    summary = summarize(scenario, log, run, found)
    row = {
        "controller": controller,
        "fault": fault,
        "survived": not run["fell"] and not run["stopped_early"],
        "fall": run["fall"],
        "sim_time_s": run["sim_time_s"],
        "qp_failures": summary["qp_failures"],
        "injected": injected_count(scenario, log),
        "distance_m": found["com_final_m"][0] - found["com_initial_m"][0],
    }
    if "steps_completed" in found:
        row["steps"] = f"{found['steps_completed']}/{found['steps_scheduled']}"
        row["slip_mm"] = 1e3 * found["stance_slip_max_m"]
        row["measure"] = f"ZMP excursion {1e3 * found['zmp_excursion_max_m']:.1f} mm"
    else:
        gait = load_task_gait(scenario.task, scenario.model)
        human = judge_human_walking(log, gait, run, scenario.task.zmp_margin).summary
        row["steps"] = str(human["steps"])
        row["slip_mm"] = 1e3 * human["slip_max"]
        row["measure"] = f"speed {100 * human['speed_error']:+.1f} % of v_hip"
    return row


def markdown(rows: list[dict]) -> str:
    lines = [
        "| controller | fault | survived | steps | QP failures held (injected) | distance [m] | "
        "slip max [mm] | measure |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        survived = "yes" if r["survived"] else f"no (fall at {r['fall']['time']:.2f} s)"
        lines.append(
            f"| {BASES[r['controller']][0]} | {FAULTS[r['fault']][0]} | {survived} | "
            f"{r['steps']} | {r['qp_failures']} ({r['injected']}) | {r['distance_m']:.3f} | "
            f"{r['slip_mm']:.2f} | {r['measure']} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controllers", nargs="+", choices=list(BASES), default=list(BASES))
    parser.add_argument("--faults", nargs="+", choices=list(FAULTS), default=DEFAULT_FAULTS)
    parser.add_argument("--zmp-steps", type=int, default=4, help="steps of the ZMP walks")
    parser.add_argument("--seed", type=int, default=0, help="the faults' seed (another --output)")
    parser.add_argument("--output", type=Path, default=Path("results/faults"))
    parser.add_argument(
        "--com-velocity-filter",
        type=float,
        metavar="TAU",
        help="the separate planner's COM velocity filtered, time constant TAU [s]",
    )
    parser.add_argument(
        "--low-pass", action="store_true", help="that filter without the LIPM's prediction"
    )
    parser.add_argument(
        "--com-velocity-period", type=float, metavar="P", help="that filter's period [s]"
    )
    parser.add_argument("--table-only", action="store_true", help="tabulate the saved rows")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    rows_file = args.output / "rows.jsonl"
    saved = {}
    if rows_file.is_file():
        for line in rows_file.read_text().splitlines():
            row = json.loads(line)
            saved[(row["controller"], row["fault"])] = row
    if not args.table_only:
        for controller in args.controllers:
            for fault in args.faults:
                if (controller, fault) in saved:
                    continue
                row = run_row(
                    controller,
                    fault,
                    args.zmp_steps,
                    args.seed,
                    velocity_filter=args.com_velocity_filter,
                    predict=not args.low_pass,
                    filter_period=args.com_velocity_period,
                )
                saved[(controller, fault)] = row
                with rows_file.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                print(markdown([row]).splitlines()[-1], file=sys.stderr, flush=True)
    wanted = [(c, f) for c in args.controllers for f in args.faults if (c, f) in saved]
    print(markdown([saved[key] for key in wanted]))
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
