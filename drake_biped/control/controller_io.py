"""What the QP controller reports: the layout of its `diagnostics` port, shared by the
controller (which writes it) and the records, metrics and figures (which read it). The
`output_tracking` layout is the task's (`Task.tracked`), saved in the log with it."""

import numpy as np

from drake_biped.control import tick_kernels
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.qp import QpResult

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
    # 1 when the CLF was relaxed (delta > 0) with a torque at its limit: the CLF asked for more
    # than the motors give (e.g. a heavier model than the limits were set for)
    "relaxed_at_torque_limit",
)
DIAG = {name: i for i, name in enumerate(DIAGNOSTICS)}
RELAXED = 1e-6  # a relaxation delta above this counts as relaxed
AT_LIMIT = 1e-3  # a torque within this of its limit counts as at the limit [N m]


def relaxed_at_limit(delta: float, u: np.ndarray, limits: np.ndarray) -> bool:
    """Whether the CLF was relaxed with some torque at its limit."""
    return delta > RELAXED and tick_kernels.any_at_limit(u, limits, AT_LIMIT)


def write_diagnostics(
    diag: np.ndarray,
    ok: bool,
    result: QpResult,
    V: float,
    delta: float,
    stance: tuple[str, ...],
    late: bool,
    tick_time: float,
    at_limit: bool = False,
) -> None:
    """Fills `diag` (the previous tick's, for the failure count) with this tick's entries:
    qp_ok, the solver's time and iterations, V, delta (0 on a failure), the mode, the late
    touchdown, the tick's time, relaxed_at_torque_limit (on a good solve only), and one more
    failure if not ok (one compiled call: tick_kernels.write_diagnostics)."""
    tick_kernels.write_diagnostics(
        diag, bool(ok), float(result.solve_time), float(V), float(delta), MODES[stance],
        int(result.iterations), bool(late), tick_time, bool(at_limit),
    )  # fmt: skip


def tracking_layout(tracked: tuple[str, ...]) -> dict[str, slice]:
    """The blocks of an `output_tracking` vector of `tracked` outputs: actual, desired, active."""
    k = len(tracked)
    return {"actual": slice(0, k), "desired": slice(k, 2 * k), "active": slice(2 * k, 3 * k)}
