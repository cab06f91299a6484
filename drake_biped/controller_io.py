"""What every walking controller reports: the layouts of its `diagnostics` and `output_tracking`
ports, shared by the controllers (which write them) and the records, metrics and figures (which
read them)."""

import functools

import numpy as np

from drake_biped.contact_mode import BOTH, ContactDecision
from drake_biped.outputs import OutputStack
from drake_biped.qp import QpResult

MODES = {BOTH: 0, ("left",): 1, ("right",): 2}
# The `diagnostics` output, one entry per name.
DIAGNOSTICS = (
    "qp_ok",  # 1 if this tick's QP solved, else 0 (the last good torques were held)
    "qp_solve_time",  # the solver's own time [s]
    "tick_time",  # wall time of the whole controller tick [s]
    "clf_value",  # V of eq. (29)
    "clf_relaxation",  # delta of eq. (33)
    "num_failures",  # QP failures so far
    "mode",  # 0 double support, 1 left stance, 2 right stance
    "qp_iterations",
    "late_touchdown",  # 1 while the controller waits for a late touchdown
)
DIAG = {name: i for i, name in enumerate(DIAGNOSTICS)}
# The `output_tracking` output: actual, desired and active flag of each of these outputs.
TRACKED = ("com_x", "com_z", "torso_pitch", "swing_x", "swing_z", "swing_pitch")


def write_diagnostics(
    diag: np.ndarray,
    ok: bool,
    result: QpResult,
    V: float,
    delta: float,
    decision: ContactDecision,
    tick_time: float,
) -> None:
    """Fills `diag` (the previous tick's, for the failure count) with this tick's entries."""
    if not ok:
        diag[DIAG["num_failures"]] += 1
    diag[DIAG["qp_ok"]] = float(ok)
    diag[DIAG["qp_solve_time"]] = result.solve_time
    diag[DIAG["clf_value"]] = V
    diag[DIAG["clf_relaxation"]] = delta if ok else 0.0
    diag[DIAG["mode"]] = MODES[decision.stance]
    diag[DIAG["qp_iterations"]] = result.iterations
    diag[DIAG["late_touchdown"]] = float(decision.late)
    diag[DIAG["tick_time"]] = tick_time


@functools.lru_cache(maxsize=16)
def _tracked_indices(names: tuple[str, ...]) -> np.ndarray:
    """Where each output goes in TRACKED; a sole's outputs are the swing sole's."""
    keys = []
    for name in names:
        for axis in ("x", "z", "pitch"):
            if name.endswith(f"_sole_{axis}"):
                name = f"swing_{axis}"
        keys.append(TRACKED.index(name))
    return np.array(keys)


def tracking_vector(outputs: OutputStack) -> np.ndarray:
    """[actual, desired, active] of TRACKED; the swing sole's entries take its outputs' names."""
    k = len(TRACKED)
    j = _tracked_indices(tuple(outputs.names))
    values = np.zeros(3 * k)
    values[j], values[k + j], values[2 * k + j] = outputs.y, outputs.y_d, 1.0
    return values
