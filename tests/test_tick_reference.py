"""The lean tick hands the solver the same QP as the code before it (main at commit cb88e8e):
at ticks recorded in the closed loop (tests/data/qp_reference.npz, made by
drake_biped/bench/qp_reference.py) of the stand, the ZMP walk, the unified QP and the
human-inspired walks (CLF-QP and CLF-K-QP), the Hessian, gradient, rows and bounds agree to
1e-12, entry by entry (relative to the entry, absolute below 1)."""

from pathlib import Path

import numpy as np
import pytest

from drake_biped.bench import qp_reference
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario

REFERENCE = qp_reference.load(Path(__file__).parent / "data" / "qp_reference.npz")


@pytest.fixture(scope="module", params=[stem for stem, *_ in qp_reference.RECORDED])
def recorded(request):
    controller = build_diagram(load_scenario(DIAGRAMS / f"{request.param}.yaml")).controller
    return request.param, controller, REFERENCE[request.param]


def test_the_qp_data_match_the_code_before_the_lean_tick(recorded):
    stem, controller, ticks = recorded
    assert len(ticks) >= 10
    modes = set()
    for row in ticks:
        data = qp_reference.replay(controller, row)
        modes.add((data["A"].shape, row["memory"].get("stance")))  # the human walk: its stance
        for key in qp_reference.COEFFICIENTS:
            expected, actual = row[key], data[key]
            assert actual.shape == expected.shape, (stem, row["t"], key)
            finite = np.isfinite(expected)
            np.testing.assert_array_equal(np.isfinite(actual), finite, err_msg=f"{stem} {key}")
            e, a = expected[finite], actual[finite]
            error = np.abs(a - e) / np.maximum(1.0, np.abs(e))
            assert np.max(error, initial=0.0) <= 1e-12, (stem, row["t"], key, np.max(error))
    if stem != "stand":  # walks: two contact modes recorded (double and single, or both stances)
        assert len(modes) >= 2, (stem, modes)
