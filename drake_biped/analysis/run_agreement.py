"""Do two runs of one scenario walk alike? The check CI makes between the supported Drakes.

`make demo` on the oldest and on the newest supported (Python, Drake) pair must give the same
walk: the same steps, and the other figures within a relative tolerance (1 % by default); a
figure that is 0 in one run must be 0 in the other. Two kinds of walk have different figures:
- a ZMP walk (its summary.json has the scheduled walk's metrics): steps completed, distance,
  ZMP excursion and stance slip (`drake_biped.run.simulate`'s summary);
- a human-inspired walk (task HumanWalking, no schedule): the steps its task counted (the log's
  walking_state), distance, the hip-velocity and torso RMS and the peak torque.
Records of different kinds, or of no walk (standing), cannot be compared: a one-line error.
"""

import dataclasses
import json
from pathlib import Path

import numpy as np

from drake_biped.cli import InputFileError, UserInputError

DEFAULT_RTOL = 0.01


@dataclasses.dataclass(frozen=True)
class Figure:
    key: str  # in Walk.figures
    label: str
    scale: float  # to the label's unit
    exact: bool  # must be equal (a count), else within the relative tolerance


ZMP_WALK_FIGURES = (
    Figure("steps_completed", "steps completed", 1, True),
    Figure("distance_walked_m", "distance walked [m]", 1.0, False),
    Figure("zmp_excursion_max_m", "ZMP excursion max [mm]", 1e3, False),
    Figure("stance_slip_max_m", "stance slip max [um]", 1e6, False),
)
HUMAN_WALK_FIGURES = (
    Figure("steps", "steps walked", 1, True),
    Figure("distance_walked_m", "distance walked [m]", 1.0, False),
    Figure("hip_velocity_rms", "hip velocity RMS [mm/s]", 1e3, False),
    Figure("torso_rms", "torso RMS [mrad]", 1e3, False),
    Figure("peak_torque_Nm", "peak torque [N m]", 1.0, False),
)
FIGURES = {"ZMP walk": ZMP_WALK_FIGURES, "human-inspired walk": HUMAN_WALK_FIGURES}


@dataclasses.dataclass
class Walk:
    """What run_agreement compares of one record: its kind (a key of FIGURES), fall and figures
    (SI units, keyed by Figure.key)."""

    name: str
    kind: str
    fell: bool
    figures: dict[str, float]


@dataclasses.dataclass
class FigureAgreement:
    label: str
    values: tuple[float, float]  # in the label's unit
    relative_difference: float  # |a - b| / max(|a|, |b|), 0 when both are 0
    ok: bool


def load_summary(path: Path) -> dict:
    """The summary.json of a run, given the file or its run folder."""
    path = Path(path)
    file = path / "summary.json" if path.is_dir() else path
    if not file.is_file():
        raise InputFileError(f"{file} not found: give a run folder or its summary.json")
    return json.loads(file.read_text())


def walking_steps(log_file: Path) -> int:
    """The touchdowns a human-inspired task counted: the rises of walking_state's step count."""
    from drake_biped.tasks.human_walking import WALKING_STATE

    if not Path(log_file).is_file():
        raise InputFileError(f"{log_file} not found: a human-inspired walk's steps are in its log")
    with np.load(log_file) as data:
        if "walking_state" not in data.files:
            raise InputFileError(f"{log_file} has no walking_state: not a human walk's log")
        steps = data["walking_state"][:, WALKING_STATE.index("steps")]
    return int(np.count_nonzero(np.diff(steps) > 0))


def walk_of(summary: dict, name: str, steps: int | None = None) -> Walk:
    """The Walk of a record's summary; `steps`: a human-inspired walk's count (walking_steps).
    Raises UserInputError (one line, naming the record) for a record that is not a walk."""
    metrics = summary.get("metrics", {})
    task = summary.get("task", summary.get("controller", "?"))
    try:
        if "steps_completed" in metrics:
            figures = {f.key: float(metrics[f.key]) for f in ZMP_WALK_FIGURES}
            return Walk(name, "ZMP walk", bool(summary["fell"]), figures)
        if task == "HumanWalking":
            if steps is None:
                raise UserInputError(f"{name}: a human-inspired walk needs its log's step count")
            rms = metrics["output_rms"]
            figures = {
                "steps": float(steps),
                "distance_walked_m": metrics["com_final_m"][0] - metrics["com_initial_m"][0],
                "hip_velocity_rms": rms["hip_velocity"],
                "torso_rms": rms["torso"],
                "peak_torque_Nm": max(metrics["peak_torque_Nm"].values()),
            }
            return Walk(name, "human-inspired walk", bool(summary["fell"]), figures)
    except KeyError as missing:
        raise UserInputError(
            f"{name}: summary.json has no {missing} (a record of an older version? run it again)"
        ) from None
    raise UserInputError(
        f"{name}: a run of task {task} is no walk; compare_runs compares two ZMP walks "
        "or two human-inspired walks"
    )


def load_walk(path: Path) -> Walk:
    """The Walk of a run folder (or its summary.json; a human-inspired walk's log.npz beside)."""
    path = Path(path)
    summary = load_summary(path)
    folder = path if path.is_dir() else path.parent
    human = summary.get("task") == "HumanWalking"
    steps = walking_steps(folder / "log.npz") if human else None
    return walk_of(summary, str(path), steps)


def compare_walks(a: Walk, b: Walk, rtol: float = DEFAULT_RTOL) -> list[FigureAgreement]:
    """One FigureAgreement for `fell` (both must be False) and one per figure of the walks' kind;
    walks of different kinds are a UserInputError."""
    if a.kind != b.kind:
        raise UserInputError(
            f"{a.name} is a {a.kind}, {b.name} a {b.kind}: compare two runs of one scenario"
        )
    rows = [FigureAgreement("fell", (float(a.fell), float(b.fell)), 0.0, not (a.fell or b.fell))]
    for figure in FIGURES[a.kind]:
        x, y = (walk.figures[figure.key] * figure.scale for walk in (a, b))
        largest = max(abs(x), abs(y))
        relative = abs(x - y) / largest if largest > 0 else 0.0
        ok = x == y if figure.exact else relative <= rtol
        rows.append(FigureAgreement(figure.label, (x, y), relative, ok))
    return rows


def agreement_table(rows: list[FigureAgreement], names: tuple[str, str]) -> str:
    """A markdown table of the figures, their relative difference and the verdict."""
    lines = [
        f"| figure | {names[0]} | {names[1]} | relative difference | agree |",
        "|---|---|---|---|---|",
    ]
    for row in rows:
        a, b = (f"{v:.6g}" for v in row.values)
        verdict = "yes" if row.ok else "NO"
        lines.append(
            f"| {row.label} | {a} | {b} | {100 * row.relative_difference:.2g} % | {verdict} |"
        )
    return "\n".join(lines)
