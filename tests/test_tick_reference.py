"""The lean tick hands the solver the same QP as the code before it (main at commit cb88e8e):
at ticks recorded in the closed loop (tests/data/qp_reference.npz, made by
drake_biped/bench/qp_reference.py) of the stand, the ZMP walk, the unified QP and the
human-inspired walks (CLF-QP and CLF-K-QP), the Hessian, gradient, rows and bounds agree to
1e-12, entry by entry (relative to the entry, absolute below 1), with the robot evaluated by
Drake's calls as when they were recorded.

The compiled planar dynamics (control/planar_dynamics.py, the default) is checked apart: its
QP data against Drake's path on the same ticks, to 1e-11. Its terms agree with Drake's to
2e-15 relative (tests/test_planar_dynamics.py checks 1e-12 term by term); the QP's entries that
are small differences of large terms amplify that rounding (measured, kernel against Drake's
path: the stand 2.3e-14, the walks' gradients f 0.7-1.4e-12, the CLF-K bound 2 (k - R)(...)
with k - R = -0.006 of momenta of 0.26 1.6e-12), and a wrong term moves them far more."""

from pathlib import Path

import numpy as np
import pytest

from drake_biped.bench import qp_reference
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.control import robot_model
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario

REFERENCE = qp_reference.load(Path(__file__).parent / "data" / "qp_reference.npz")


def _controller(stem: str, compiled: bool):
    """The scenario's controller, its robot evaluated (at build too: the human tasks' tables)
    by the compiled kernel or by Drake's calls."""
    default, robot_model.COMPILED_DYNAMICS = robot_model.COMPILED_DYNAMICS, compiled
    try:
        return build_diagram(load_scenario(DIAGRAMS / f"{stem}.yaml")).controller
    finally:
        robot_model.COMPILED_DYNAMICS = default


@pytest.fixture(scope="module", params=[stem for stem, *_ in qp_reference.RECORDED])
def recorded(request):
    """(stem, controller with Drake's calls, controller with the compiled kernel, ticks)."""
    stem = request.param
    return stem, _controller(stem, False), _controller(stem, True), REFERENCE[stem]


def _relative_error(expected: np.ndarray, actual: np.ndarray, what) -> float:
    assert actual.shape == expected.shape, what
    finite = np.isfinite(expected)
    np.testing.assert_array_equal(np.isfinite(actual), finite, err_msg=str(what))
    e, a = expected[finite], actual[finite]
    return float(np.max(np.abs(a - e) / np.maximum(1.0, np.abs(e)), initial=0.0))


def test_the_qp_data_match_the_code_before_the_lean_tick(recorded):
    stem, controller, _, ticks = recorded
    assert controller.robot.kernel is None
    assert len(ticks) >= 10
    modes = set()
    for row in ticks:
        data = qp_reference.replay(controller, row)
        modes.add((data["A"].shape, row["memory"].get("stance")))  # the human walk: its stance
        for key in qp_reference.COEFFICIENTS:
            error = _relative_error(row[key], data[key], (stem, row["t"], key))
            assert error <= 1e-12, (stem, row["t"], key, error)
    if stem != "stand":  # walks: two contact modes recorded (double and single, or both stances)
        assert len(modes) >= 2, (stem, modes)


def test_the_compiled_dynamics_give_drakes_qp_data(recorded):
    stem, drakes_controller, controller, ticks = recorded
    assert controller.robot.kernel is not None, "the compiled dynamics are off for this model"
    for row in ticks:
        drakes = qp_reference.replay(drakes_controller, row)
        data = qp_reference.replay(controller, row)
        for key in qp_reference.COEFFICIENTS:
            error = _relative_error(drakes[key], data[key], (stem, row["t"], key))
            assert error <= 1e-11, (stem, row["t"], key, error)
