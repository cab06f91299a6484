"""What the QP controller reports: the layout of its `diagnostics` port, shared by the
controller (which writes it) and the records, metrics and figures (which read it). The
`output_tracking` layout is the task's (`Task.tracked`), saved in the log with it."""

from drake_biped.control.contact_mode import BOTH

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


def tracking_layout(tracked: tuple[str, ...]) -> dict[str, slice]:
    """The blocks of an `output_tracking` vector of `tracked` outputs: actual, desired, active."""
    k = len(tracked)
    return {"actual": slice(0, k), "desired": slice(k, 2 * k), "active": slice(2 * k, 3 * k)}
