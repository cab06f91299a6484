"""Every figure and table of the chapter from one command: the pieces and their runner.

`run_pieces` runs the pieces (PIECES, in order) into one folder, OUT/<piece>/: the apps that
make the chapter's figures and tables, each in its own process, as its README section runs it
(a crash or a failed check of one piece does not stop the others), plus two small in-process
pieces (Table 1's parameters and Fig. 4's coordinates, read from the scenario and model files),
and records each one's status and wall time in OUT/pieces.json. reproduction_report.py then
writes OUT/reproduction.md from their outputs.

--quick shortens every walk (seconds instead of minutes: a smoke run of the whole chain; its
verdicts are of those short walks, not the chapter's). The push-robustness maps are redrawn
from the default sweep's committed rows, never re-run (a 3-hour sweep).
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DIAGRAMS = ROOT / "diagrams"
SWEEP = DIAGRAMS / "sweeps" / "default.yaml"
SWEEP_ROWS = ROOT / "docs" / "figures" / "push_maps" / "default" / "rows.csv"

# Short walks of --quick [s]: part of the ZMP walks' initial double support, a human-inspired
# step, the push on step 1 (near 0.76 s) to the touchdown after the pushed step.
QUICK = {"zmp_duration": 0.6, "zmp_steps": 1, "human_duration": 1.0, "push_duration": 1.5}


def scenario_variant(
    source: Path, target: Path, duration: float, push_step: int | None = None
) -> Path:
    """A copy of a scenario file with its duration (and its !AtPhase push's step) changed, for
    --quick; checked by loading it back (a pattern not found, or found twice, raises)."""
    from drake_biped.scenario import load_scenario

    text, n = re.subn(r"(?m)^duration: .*$", f"duration: {duration}", source.read_text())
    if n != 1:
        raise ValueError(f"{source}: {n} top-level duration lines, expected 1")
    if push_step is not None:
        text, n = re.subn(r"step: \d+\}", f"step: {push_step}}}", text)
        if n != 1:
            raise ValueError(f"{source}: {n} push trigger steps, expected 1")
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text)
    scenario = load_scenario(target)
    assert scenario.duration == duration, target
    assert push_step is None or scenario.push.trigger.step == push_step, target
    return target


def _zmp_args(folder: Path, quick: bool) -> list[str]:
    args = ["apps/compare_zmp_controllers.py", "--output", str(folder)]
    if quick:
        args += ["--steps", str(QUICK["zmp_steps"]), "--duration", str(QUICK["zmp_duration"])]
    return args


def _human_args(folder: Path, quick: bool) -> list[str]:
    scenario = DIAGRAMS / "human_walking.yaml"
    args = ["--output", str(folder)]
    if quick:
        duration = QUICK["human_duration"]
        scenario = scenario_variant(scenario, folder / "quick" / scenario.name, duration)
        args += ["--window", "0", str(duration)]
    return ["apps/human_walking_figures.py", "--scenario", str(scenario), *args]


def _push_args(folder: Path, quick: bool) -> list[str]:
    args = ["apps/compare_push_controllers.py", "--output", str(folder)]
    for flag, name in (("--clf-qp", "push_clf_qp.yaml"), ("--clf-k-qp", "push_clf_k_qp.yaml")):
        path = DIAGRAMS / name
        if quick:  # pushed on step 1, not 5: the push happens within the short walk
            path = scenario_variant(path, folder / "quick" / name, QUICK["push_duration"], 1)
        args += [flag, str(path)]
    return args


def _maps_args(folder: Path, quick: bool) -> list[str]:
    """The maps redrawn from a copy of the committed rows (the app draws beside its rows)."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(SWEEP_ROWS, folder / "rows.csv")
    rows = str(folder / "rows.csv")
    return ["apps/push_map.py", "--sweep", str(SWEEP), "--results", rows, "--maps-only"]


def write_table1(folder: Path, quick: bool) -> None:
    """table1.json: the chapter's Table 1 parameters as the ZMP scenarios set them, and the
    models' total masses (README "AMBER 3 parameters")."""
    from drake_biped.plant import make_control_plant
    from drake_biped.scenario import load_scenario

    found = {}
    for name in ("zmp_walking", "unified_qp", "unified_qp_terminal"):
        scenario = load_scenario(DIAGRAMS / f"{name}.yaml")
        gait = scenario.task.gait
        mpc = getattr(scenario.task, "planner", None) or scenario.task.mpc
        found[name] = {
            "t_ss": gait.t_ss,
            "t_ds": gait.t_ds,
            "mpc_dt": mpc.dt,
            "mpc_horizon": mpc.horizon_steps * mpc.dt,
            "step_length": gait.step_length,
            "stride_height": gait.stride_height,
            "model": scenario.model,
            "torque_limit": scenario.controller.qp.torque_limit,
        }
    masses = {}
    for model in ("package://drake_biped/amber3.urdf", "package://drake_biped/amber3_human.urdf"):
        plant = make_control_plant(model)
        masses[model] = plant.CalcTotalMass(plant.CreateDefaultContext())
    folder.mkdir(parents=True, exist_ok=True)
    record = {"scenarios": found, "total_mass_kg": masses}
    (folder / "table1.json").write_text(json.dumps(record, indent=1))


def write_model_coordinates(folder: Path, quick: bool) -> None:
    """model.json (links, joints, actuators, coordinates of the push-recovery model, set B) and
    model_coordinates.png (its links at the gait's post-impact state, each joint named)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_biped.control.robot_model import RobotModel
    from drake_biped.scenario import load_scenario
    from drake_biped.tasks.human_walking import load_task_gait, periodic_orbit_state

    scenario = load_scenario(DIAGRAMS / "human_walking.yaml")
    robot = RobotModel(scenario.model)
    plant, context = robot.plant, robot.context
    x = periodic_orbit_state(robot, load_task_gait(scenario.task, scenario.model))
    plant.SetPositions(context, x[: plant.num_positions()])
    instance = plant.GetJointByName("base").child_body().model_instance()
    links = [plant.get_body(i).name() for i in plant.GetBodyIndices(instance)]
    joints = []
    for i in plant.GetJointIndices():
        joint = plant.get_joint(i)
        if joint.num_positions() == 0:
            continue
        joints.append(
            {
                "name": joint.name(),
                "type": joint.type_name(),
                "parent": joint.parent_body().name(),
                "child": joint.child_body().name(),
                "positions": joint.num_positions(),
            }
        )
    actuated = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices()]
    coordinates = [plant.GetPositionNames()[k] for k in range(plant.num_positions())]
    record = {
        "model": scenario.model,
        "links": links,
        "joints": joints,
        "actuated_joints": actuated,
        "num_positions": plant.num_positions(),
        "num_actuators": plant.num_actuators(),
        "coordinates": coordinates,
    }
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "model.json").write_text(json.dumps(record, indent=1))

    def origin(body_name: str):  # a URDF link's frame is at its parent joint
        return plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(body_name)).translation()

    fig, ax = plt.subplots(figsize=(5, 6))
    torso = plant.GetBodyByName("torso")
    torso_com = plant.EvalBodyPoseInWorld(context, torso) @ torso.CalcCenterOfMassInBodyFrame(
        context
    )
    hip = origin("torso")
    ax.plot([hip[0], torso_com[0]], [hip[2], torso_com[2]], "k-", lw=3, alpha=0.6)
    for joint in joints:
        xyz = origin(joint["child"])
        if joint["parent"] != "world":
            parent = origin(joint["parent"])
            ax.plot([parent[0], xyz[0]], [parent[2], xyz[2]], "k-", lw=3, alpha=0.6)
        ax.plot(xyz[0], xyz[2], "o", color="tab:blue")
        side = -1 if joint["name"].startswith("right") else 1
        ax.annotate(
            f"{joint['name']} ({joint['type']}, {joint['positions']})",
            (xyz[0], xyz[2]),
            xytext=(8 * side, 12 if joint["parent"] == "world" else 0),
            textcoords="offset points",
            ha="left" if side > 0 else "right",
            fontsize=7,
        )
    com = plant.CalcCenterOfMassPositionInWorld(context)
    ax.plot(com[0], com[2], "rx", label="COM")
    ax.axhline(0.0, color="0.5", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(-0.8, 0.6)
    ax.set_xlabel("x [m] (walking direction)")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{Path(scenario.model).name}: after a touchdown (gait x+)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "model_coordinates.png", dpi=120)
    plt.close(fig)


@dataclasses.dataclass(frozen=True)
class Piece:
    name: str  # --only NAME; its outputs go to OUT/<name>/
    makes: str  # the chapter's figures and tables it makes
    app_args: Callable[[Path, bool], list[str]] | None = None  # an app's argv (from ROOT)
    build: Callable[[Path, bool], None] | None = None  # or an in-process builder
    quick_exit_ok: tuple[int, ...] = (0,)  # exit codes that pass under --quick


PIECES = (
    Piece("table1", "Table 1 (simulation parameters; the model's parameters)", build=write_table1),
    Piece("fig4", "Fig. 4 (the model's coordinates)", build=write_model_coordinates),
    Piece("compare_zmp", "Figs. 1-3 (unified QP with/without terminal constraints)", _zmp_args),
    Piece("human_walking", "Fig. 5 (outputs of the unperturbed human-inspired walk)", _human_args),
    # Exit 1 under --quick: fewer than 10 steps after the push in a short walk, the app says so.
    Piece("push_compare", "Table 2, Figs. 5-6 (the push)", _push_args, quick_exit_ok=(0, 1)),
    Piece("push_maps", "beyond the chapter: push-robustness maps (redrawn)", _maps_args),
)
PIECE_NAMES = tuple(p.name for p in PIECES)


@dataclasses.dataclass
class PieceResult:
    name: str
    status: str  # "ok" or "failed"
    seconds: float
    detail: str  # the exit code or the exception's last line
    load: tuple[float, float]  # 1-minute load average at its start and end
    cpu_seconds: float  # CPU time (user + system) of this process and its children in it


def _cpu_seconds() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)  # (the apps, once they ended)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _run_app(args: list[str], folder: Path, echo: Callable[[str], None]) -> int:
    """Runs an app in its own process from the repository root; its stdout goes to
    folder/stdout.txt, its stderr (the progress) to folder/stderr.txt and to `echo`."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "stdout.txt", "w") as out, open(folder / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [sys.executable, "-u", *args], cwd=ROOT, stdout=out, stderr=subprocess.PIPE, text=True
        )
        for line in proc.stderr:
            err.write(line)
            echo("    " + line.rstrip())
        return proc.wait()


def run_pieces(
    out: Path,
    only: list[str] | None = None,
    quick: bool = False,
    echo: Callable[[str], None] = print,
) -> list[PieceResult]:
    """Runs the pieces (all, or those named in `only`) into out/<piece>/, one after the other,
    and records each one's status and wall time in out/pieces.json (kept for the pieces not
    run this time)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    chosen = [p for p in PIECES if not only or p.name in only]
    results = []
    for i, piece in enumerate(chosen, 1):
        folder = out / piece.name
        echo(f"[{i}/{len(chosen)}] {piece.name}: {piece.makes}")
        start, load0, cpu0 = time.perf_counter(), os.getloadavg()[0], _cpu_seconds()
        try:
            if piece.build is not None:
                piece.build(folder, quick)
                ok, detail = True, "built"
            else:
                args = piece.app_args(folder, quick)
                echo("    $ python " + " ".join(args))
                code = _run_app(args, folder, echo)
                ok = code in (piece.quick_exit_ok if quick else (0,))
                detail = f"exit {code}"
        except Exception as e:  # a piece's bug: reported, the others still run
            traceback.print_exc()
            ok, detail = False, f"{type(e).__name__}: {e}"
        seconds = time.perf_counter() - start
        load = (load0, os.getloadavg()[0])
        status = "ok" if ok else "failed"
        result = PieceResult(piece.name, status, seconds, detail, load, _cpu_seconds() - cpu0)
        results.append(result)
        echo(f"[{i}/{len(chosen)}] {piece.name}: {result.status} ({detail}) in {seconds:.1f} s")
    previous = out / "pieces.json"
    record = json.loads(previous.read_text()) if previous.is_file() else {"pieces": {}}
    record["quick"] = quick
    record["commit"] = commit = _commit()
    record["finished_utc"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    record["cpus"] = os.cpu_count()
    for r in results:
        record["pieces"][r.name] = {**dataclasses.asdict(r), "commit": commit, "quick": quick}
    (out / "pieces.json").write_text(json.dumps(record, indent=1))
    return results


def _commit() -> str:
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        )
        head = rev.stdout.strip()
        if rev.returncode != 0 or not head:  # not a git checkout (an unpacked archive)
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except OSError:
        return "unknown"
    return head + (" (uncommitted changes in the tree)" if dirty else "")
