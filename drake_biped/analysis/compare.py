"""Side-by-side comparison of walking runs: the table of apps/compare_zmp_controllers.py.

A run is a folder written by `drake_biped.run.simulate` (log.npz, summary.json). Each row holds
what the plant did (distance, steps, ZMP excursion, slip, from the run's metrics), how well the
outputs were tracked (RMS per output), how smooth the torques were, and what the controller
cost (QP failures, tick time).

Two measures of torque chattering, both over every joint and tick of the run:
- `torque_rate_rms`: the RMS of du/dt [N m/s] (finite differences between control ticks), which
  also counts the smooth changes of a step;
- `torque_chatter_rms`: the RMS of u minus its centred moving average over CHATTER_WINDOW [N m],
  which keeps only what changes faster than ~CHATTER_WINDOW: the chattering of the chapter's
  Fig. 2 (left), not the torque profile of a step; also within single and within double support
  (the controller's mode), leaving out the windows across a contact switch, where the torques
  step on purpose.
Both, and the peak torque, are taken up to the first failed QP tick (`first_qp_failure_s`) of a
run that fell, over the whole run otherwise.
"""

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np

from drake_biped.analysis.records import RunLog, load_log
from drake_biped.cli import InputFileError
from drake_biped.control.controller_io import DIAGNOSTICS

CHATTER_WINDOW = 0.02  # [s] centred moving average that torque_chatter_rms removes
# Output RMS columns: (tracked output's name, column, scale to the column's unit).
OUTPUT_COLUMNS = (
    ("com_x", "rms_com_x_mm", 1e3),
    ("com_z", "rms_com_z_mm", 1e3),
    ("torso_pitch", "rms_torso_mrad", 1e3),
    ("swing_x", "rms_swing_x_mm", 1e3),
    ("swing_z", "rms_swing_z_mm", 1e3),
    ("swing_pitch", "rms_swing_pitch_mrad", 1e3),
)


@dataclasses.dataclass
class ComparedRun:
    """One run of the comparison: its label, folder, summary.json and log."""

    label: str
    folder: Path
    summary: dict
    log: RunLog


def load_run(folder: Path, label: str) -> ComparedRun:
    """Reads a run folder; raises InputFileError (a FileNotFoundError) naming the missing file."""
    folder = Path(folder)
    for name in ("summary.json", "log.npz"):
        if not (folder / name).is_file():
            raise InputFileError(f"{folder / name} not found: run the scenario first")
    summary = json.loads((folder / "summary.json").read_text())
    return ComparedRun(label, folder, summary, load_log(folder / "log.npz"))


def torque_rate_rms(t: np.ndarray, u: np.ndarray) -> float:
    """RMS of du/dt over all joints and ticks [N m/s]; 0 for fewer than two samples."""
    if len(t) < 2:
        return 0.0
    rate = np.diff(u, axis=0) / np.diff(t)[:, None]
    return float(np.sqrt(np.mean(rate**2)))


def torque_chatter_rms(
    t: np.ndarray,
    u: np.ndarray,
    window: float = CHATTER_WINDOW,
    where: np.ndarray | None = None,
) -> float | None:
    """RMS of u minus its centred moving average over `window` [s], all joints [N m].

    Only the samples with a full window are counted (the ends are dropped), and of those only
    the ones `where` is True (e.g. single support); None when none is left.
    """
    if len(t) < 2:
        return None
    dt = float(np.median(np.diff(t)))
    half = max(1, int(round(0.5 * window / dt)))
    width = 2 * half + 1
    if len(t) < width:
        return None
    kernel = np.ones(width) / width
    smooth = np.column_stack(
        [np.convolve(u[:, j], kernel, mode="valid") for j in range(u.shape[1])]
    )
    residual = u[half : len(u) - half] - smooth
    if where is not None:
        residual = residual[np.asarray(where)[half : len(u) - half]]
    if len(residual) == 0:
        return None
    return float(np.sqrt(np.mean(residual**2)))


def steady_samples(t: np.ndarray, mode: np.ndarray, window: float = CHATTER_WINDOW) -> np.ndarray:
    """True where the support mode is the same over the centred `window` [s] around a sample:
    the torque steps at lift-off and touchdown are left out of the per-phase chatter."""
    if len(t) < 2:
        return np.ones(len(t), bool)
    half = max(1, int(round(0.5 * window / float(np.median(np.diff(t))))))
    change = np.concatenate([[0.0], (np.diff(mode) != 0).astype(float)])  # at the new mode
    # A change at sample c lies in the windows of samples c - half .. c + half - 1.
    near = np.convolve(change, np.ones(2 * half), mode="full")[half : half + len(t)]
    return near == 0


def comparison_row(run: ComparedRun) -> dict:
    """The table row of one run (units in the column names; None where not applicable)."""
    s, log = run.summary, run.log
    m = s.get("metrics", {})
    rms = m.get("output_rms", {})
    skip = 1  # the first tick includes initialization
    failures = log.diagnostics[:, DIAGNOSTICS.index("num_failures")]
    failed = np.flatnonzero(failures > failures[0])
    # In a run that fell, the torque measures stop at its first failed tick: from there the
    # controller held torques while the robot went down, which is not the controller's chattering.
    end = int(failed[0]) if len(failed) and s.get("fell") else len(log.t)
    t, u = log.t[skip:end], log.u[skip:end]
    mode = log.diagnostics[skip:end, DIAGNOSTICS.index("mode")]  # the controller's
    relaxation = log.diagnostics[skip:end, DIAGNOSTICS.index("clf_relaxation")]
    steady = steady_samples(t, mode)
    single = mode != 0
    row = {
        "controller": run.label,
        "scenario": s.get("scenario"),
        "fell": bool(s.get("fell")),
        "sim_time_s": s.get("sim_time_s"),
        "steps": f"{m.get('steps_completed', 0)}/{m.get('steps_scheduled', 0)}",
        "distance_m": m.get("distance_walked_m"),
        "zmp_excursion_max_mm": _scaled(m.get("zmp_excursion_max_m"), 1e3),
        "stance_slip_max_um": _scaled(m.get("stance_slip_max_m"), 1e6),
        "com_drift_max_mm": _scaled(m.get("com_drift_max_m"), 1e3),  # standing runs
    }
    for name, column, scale in OUTPUT_COLUMNS:
        row[column] = _scaled(rms.get(name), scale)
    row.update(
        {
            "peak_torque_Nm": float(np.abs(u).max()) if len(u) else None,
            "torque_rate_rms_Nm_per_s": torque_rate_rms(t, u),
            "torque_chatter_rms_Nm": torque_chatter_rms(t, u),
            "torque_chatter_ss_Nm": torque_chatter_rms(t, u, where=single & steady),
            "torque_chatter_ds_Nm": torque_chatter_rms(t, u, where=~single & steady),
            # The largest CLF relaxation delta of eq. (33) [V/s] (0 when the CLF always held).
            "clf_relaxation_max": float(np.max(relaxation)) if len(relaxation) else None,
            "qp_failures": s.get("qp_failures"),
            "first_qp_failure_s": float(log.t[failed[0]]) if len(failed) else None,
            "tick_median_us": s.get("tick_median_us"),
            "tick_p99_us": s.get("tick_p99_us"),
            "qp_solve_median_us": s.get("qp_solve_median_us"),
            "real_time_factor": s.get("real_time_factor"),
        }
    )
    return row


def _scaled(value, scale: float):
    return None if value is None else float(value) * scale


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def markdown_table(rows: list[dict]) -> str:
    """The rows as a Markdown table, one run per column (the rows are long)."""
    if not rows:
        return ""
    keys = list(rows[0])
    lines = ["| | " + " | ".join(_cell(r["controller"]) for r in rows) + " |"]
    lines.append("|---" * (len(rows) + 1) + "|")
    for key in keys[1:]:
        lines.append(f"| {key} | " + " | ".join(_cell(r.get(key)) for r in rows) + " |")
    return "\n".join(lines) + "\n"


def write_tables(rows: list[dict], folder: Path) -> tuple[Path, Path]:
    """Writes comparison.md and comparison.csv (one run per CSV row) into `folder`."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    md, csv_path = folder / "comparison.md", folder / "comparison.csv"
    md.write_text(markdown_table(rows))
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return md, csv_path


def run_study(
    scenario_paths: list[Path], output: Path, reuse: bool = False, duration: float | None = None
) -> list[dict]:
    """Simulates each scenario into output/<scenario name>/ (or reads the runs saved there with
    `reuse`), writes comparison.md and comparison.csv into `output` and returns the rows: the
    comparison table of any set of scenarios (diagrams/studies/)."""
    from drake_biped.run import run_scenario  # the simulation stack only when a study runs
    from drake_biped.scenario import load_scenario

    rows = []
    for path in scenario_paths:
        scenario = load_scenario(path)
        if duration is not None:
            scenario = dataclasses.replace(scenario, duration=duration)
        folder = Path(output) / scenario.name
        if not reuse:
            run_scenario(scenario, folder, save_figures=False)
        rows.append(comparison_row(load_run(folder, scenario.name)))
    write_tables(rows, Path(output))
    return rows
