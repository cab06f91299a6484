"""Do two runs of one scenario walk alike? The check CI makes between the supported Drakes.

`make demo` on the oldest and on the newest supported (Python, Drake) pair must give the same
walk: the same steps, and distance, ZMP excursion and stance slip within a relative tolerance
(1 % by default). Reads the runs' summary.json (`drake_biped.run.simulate`); a figure that is 0
in one run must be 0 in the other.
"""

import dataclasses
import json
from pathlib import Path

from drake_biped.cli import InputFileError

DEFAULT_RTOL = 0.01
# (key in summary["metrics"], label, scale to the label's unit, exact): the figures checked.
CHECKED_FIGURES = (
    ("steps_completed", "steps completed", 1, True),
    ("distance_walked_m", "distance walked [m]", 1.0, False),
    ("zmp_excursion_max_m", "ZMP excursion max [mm]", 1e3, False),
    ("stance_slip_max_m", "stance slip max [um]", 1e6, False),
)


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


def compare_walks(a: dict, b: dict, rtol: float = DEFAULT_RTOL) -> list[FigureAgreement]:
    """One FigureAgreement per CHECKED_FIGURES entry, and one for `fell` (both must be False)."""
    rows = [
        FigureAgreement(
            "fell", (float(a["fell"]), float(b["fell"])), 0.0, not (a["fell"] or b["fell"])
        )
    ]
    for key, label, scale, exact in CHECKED_FIGURES:
        x, y = (float(s["metrics"][key]) * scale for s in (a, b))
        largest = max(abs(x), abs(y))
        relative = abs(x - y) / largest if largest > 0 else 0.0
        rows.append(FigureAgreement(label, (x, y), relative, x == y if exact else relative <= rtol))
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
