import numpy as np
import pytest

from drake_biped.plant import DEFAULT_MODEL, make_control_plant
from drake_biped.scenario import AtPhase, AtTime
from drake_biped.systems.push_injector import PushInjector


@pytest.fixture(scope="module")
def plant():
    return make_control_plant(DEFAULT_MODEL)


@pytest.mark.parametrize("t, expected", [(0.99, 0.0), (1.0, 700.0), (1.049, 700.0), (1.05, 0.0)])
def test_pushes_the_torso_only_inside_its_window(plant, t, expected):
    injector = PushInjector(plant, 700.0, AtTime(time=1.0), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    context.SetTime(t)
    (push,) = injector.GetOutputPort("applied_spatial_force").Eval(context)
    assert push.body_index == plant.GetBodyByName("torso").index()
    np.testing.assert_allclose(push.p_BoBq_B, [0.0, 0.0, 0.25])
    np.testing.assert_allclose(push.F_Bq_W.translational(), [expected, 0.0, 0.0])
    np.testing.assert_allclose(push.F_Bq_W.rotational(), 0.0)


def test_negative_duration_is_rejected(plant):
    with pytest.raises(ValueError, match="push duration must be >= 0"):
        PushInjector(plant, 1.0, AtTime(), duration=-1.0, height=0.0)


def test_a_phase_trigger_starts_the_push_when_the_phase_is_reached(plant):
    """The chapter's push at rho(theta) = 0.21: checked every period, latched, then timed."""
    injector = PushInjector(plant, 700.0, AtPhase(tau=0.21), duration=0.05, height=0.25)
    context = injector.CreateDefaultContext()
    port = injector.GetOutputPort("applied_spatial_force")
    for t, tau, pushing in ((0.10, 0.20, False), (0.20, 0.21, True), (0.24, 0.30, True)):
        context.SetTime(t)
        injector.GetInputPort("phase").FixValue(context, [tau])
        context.SetDiscreteState(injector.EvalUniquePeriodicDiscreteUpdate(context))
        (push,) = port.Eval(context)
        assert push.F_Bq_W.translational()[0] == (700.0 if pushing else 0.0), t
    assert injector.start_time(context) == 0.20  # latched at the first tick past tau
    context.SetTime(0.25)  # start + duration: over, whatever the phase does
    (push,) = port.Eval(context)
    assert push.F_Bq_W.translational()[0] == 0.0
