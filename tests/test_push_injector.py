import numpy as np
import pytest

from drake_biped.plant import DEFAULT_MODEL, make_control_plant
from drake_biped.systems.push_injector import PushInjector


@pytest.fixture(scope="module")
def plant():
    return make_control_plant(DEFAULT_MODEL)


@pytest.mark.parametrize("t, expected", [(0.99, 0.0), (1.0, 700.0), (1.049, 700.0), (1.05, 0.0)])
def test_pushes_the_torso_only_inside_its_window(plant, t, expected):
    injector = PushInjector(plant, force=700.0, start=1.0, duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    context.SetTime(t)
    (push,) = injector.GetOutputPort("applied_spatial_force").Eval(context)
    assert push.body_index == plant.GetBodyByName("torso").index()
    np.testing.assert_allclose(push.p_BoBq_B, [0.0, 0.0, 0.25])
    np.testing.assert_allclose(push.F_Bq_W.translational(), [expected, 0.0, 0.0])
    np.testing.assert_allclose(push.F_Bq_W.rotational(), 0.0)


def test_negative_duration_is_rejected(plant):
    with pytest.raises(ValueError, match="push duration must be >= 0"):
        PushInjector(plant, force=1.0, start=0.0, duration=-1.0, height=0.0)
