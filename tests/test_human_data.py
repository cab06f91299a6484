"""The CWF fit on synthetic data, and the human-fit YAML round trip."""

import numpy as np
import pytest

from drake_biped.human_inspired.cwf import cwf
from drake_biped.human_inspired.geometry import read_geometry
from drake_biped.human_inspired.human_data import (
    StrideData,
    fit_cwf,
    fit_human_data,
    load_human_fit,
    save_human_fit,
)
from drake_biped.human_inspired.outputs import OUTPUT_NAMES

MODEL = "package://drake_biped/amber3_human.urdf"


@pytest.mark.parametrize(
    "alpha",
    [
        [0.15, 12.1, -0.19, -2.5, -0.22],  # a decaying knee-like hump
        [-0.12, 8.07, -0.19, 1.57, -0.19],  # growing
        [0.3, 5.0, 0.1, 0.0, 0.05],
    ],
)
def test_fit_recovers_a_synthetic_cwf(alpha):
    t = np.linspace(0.0, 0.57, 26)
    y = cwf(np.array(alpha), t)
    fitted, rms = fit_cwf(t, y)
    assert rms < 1e-6
    t_fine = np.linspace(0.0, 0.57, 200)
    np.testing.assert_allclose(cwf(fitted, t_fine), cwf(np.array(alpha), t_fine), atol=1e-5)


def test_fit_with_noise_is_as_good_as_the_noise():
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 0.57, 26)
    alpha = np.array([0.39, 10.7, -0.19, 0.63, -0.63])
    noise = 0.005 * rng.standard_normal(t.size)
    _, rms = fit_cwf(t, cwf(alpha, t) + noise)
    assert rms <= np.sqrt(np.mean(noise**2)) + 1e-9


def synthetic_stride(alpha_knee: np.ndarray) -> StrideData:
    """A stride whose outputs are known: hips swing linearly, the right knee follows a CWF."""
    t = np.linspace(0.0, 1.1396, 50, endpoint=False)
    hip_r = 0.3 - 0.9 * t
    knee_r = cwf(alpha_knee, t)
    zeros = np.zeros_like(t)
    return StrideData(
        t=t,
        hip={"r": hip_r, "l": -hip_r},
        knee={"r": knee_r, "l": zeros - 0.3},
        ankle={"r": zeros, "l": zeros},
    )


def test_fit_human_data_and_yaml_round_trip(tmp_path):
    geometry = read_geometry(MODEL)
    alpha_knee = np.array([-0.2, 6.0, 0.1, -1.0, -0.2])
    data = synthetic_stride(alpha_knee)
    fit = fit_human_data(data, geometry, source="synthetic")
    assert fit.output_names == list(OUTPUT_NAMES)
    assert fit.samples == 26 and fit.step_time == pytest.approx(25 * 1.1396 / 50)
    assert fit.rms[0] < 1e-6  # stance knee = the CWF
    assert fit.fitted == [True, True, False, True, True]
    # p_hip = -(Lt hip_r + Ls (hip_r + knee_r)) over the step, and the line through it.
    t, hip, knee = data.t[:26], data.hip["r"][:26], data.knee["r"][:26]
    slope, intercept = np.polyfit(t, -(geometry.thigh * hip + geometry.shin * (hip + knee)), 1)
    assert fit.v_hip == pytest.approx(slope) and fit.p_hip_plus == pytest.approx(intercept)
    path = tmp_path / "fit.yaml"
    save_human_fit(fit, path)
    loaded = load_human_fit(path)
    assert loaded == fit
    np.testing.assert_allclose(loaded.alpha_array()[0], fit.alpha[0])
