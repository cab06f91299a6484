"""FootWrenchSensor without moments (a run that does not log the wrench: the controllers read
Fz alone) gives the same Fx, Fz and off-sole contact count to the bit, My NaN; a walk that
leaves foot_wrench out of its logged signals walks the same to the bit through its touchdowns
(the ZMP walk confirms them by the measured Fz)."""

import dataclasses

import numpy as np
import pytest
from loop_before import foot_wrench_sensor as frozen
from pydrake.multibody.plant import ContactModel
from pydrake.systems.analysis import Simulator
from test_sensors import feet_apart  # noqa: F401 (the fixture: both feet on the ground)

from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import LoggingConfig, load_scenario
from drake_biped.systems.foot_wrench_sensor import FootWrenchSensor


def test_without_moments_the_forces_are_the_same_bits_and_my_nan(feet_apart):  # noqa: F811
    plant, _, sensor, context = feet_apart
    own = sensor.GetMyContextFromRoot(context)
    full = sensor.EvalUniquePeriodicDiscreteUpdate(own)
    lean = FootWrenchSensor(plant, moments=False)
    lean_context = lean.CreateDefaultContext()
    for name in ("contact_results", "robot_state"):
        lean.GetInputPort(name).FixValue(lean_context, sensor.GetInputPort(name).Eval(own))
    updated = lean.EvalUniquePeriodicDiscreteUpdate(lean_context)
    wrench, expected = updated.get_vector(0).value(), full.get_vector(0).value()
    assert np.all(expected[1::3] > 1.0) and np.all(np.isfinite(expected))  # both feet loaded
    forces = [3 * k + i for k in range(2) for i in (0, 1)]
    assert np.array_equal(wrench[forces], expected[forces])
    assert np.isnan(wrench[2::3]).all()
    assert updated.get_vector(1).value()[0] == full.get_vector(1).value()[0]


@pytest.mark.slow
def test_a_walk_not_logging_the_wrench_takes_the_same_steps_to_the_bit():
    # 3.2 s: the first step's lift-off (1 s) and touchdown (3 s), confirmed by the measured Fz
    walk = dataclasses.replace(load_scenario(DIAGRAMS / "zmp_walking.yaml"), duration=3.2)
    states = {}
    for signals in (None, ["state", "actuation"]):
        scenario = dataclasses.replace(walk, logging=LoggingConfig(signals))
        built = build_diagram(scenario)
        simulator = Simulator(built.diagram)
        context = simulator.get_mutable_context()
        built.set_initial_state(context)
        simulator.AdvanceTo(walk.duration)
        states[signals is None] = {
            n: built.loggers[n].FindLog(context).data() for n in signals or ("state", "actuation")
        }
        wrench = built.diagram.GetOutputPort("foot_wrench").Eval(context)
        assert np.isnan(wrench[2::3]).all() != (signals is None)  # My only where logged
    assert states[True]["state"].shape == states[False]["state"].shape
    for name in ("state", "actuation"):
        assert np.array_equal(states[True][name], states[False][name]), name


@pytest.mark.parametrize("moments", [True, False])
def test_measure_gives_the_frozen_sensors_wrench_reading_the_state_once(feet_apart, moments):  # noqa: F811
    # Against the sensor frozen before the loop's changes (tests/loop_before: always moments).
    plant, _, sensor, context = feet_apart
    if plant.get_contact_model() != ContactModel.kPoint:
        pytest.skip("the frozen sensor's hydroelastic path predates its GeometryId lookup")
    own = sensor.GetMyContextFromRoot(context)
    old = frozen.FootWrenchSensor(plant)
    old_context = old.CreateDefaultContext()
    for name in ("contact_results", "robot_state"):
        old.GetInputPort(name).FixValue(old_context, sensor.GetInputPort(name).Eval(own))
    expected = old.EvalUniquePeriodicDiscreteUpdate(old_context)
    reads = []

    def state():
        reads.append(1)
        return sensor.GetInputPort("robot_state").Eval(own)

    results = sensor.GetInputPort("contact_results").Eval(own)
    wrench, others = FootWrenchSensor(plant, moments=moments).measure(results, state)
    full = expected.get_vector(0).value()
    assert np.all(full[1::3] > 1.0) and np.all(full[2::3] != 0.0)  # both feet, moments matter
    if not moments:
        full = full.copy()
        full[2::3] = np.nan
    assert np.array_equal(wrench, full, equal_nan=True)
    assert others == expected.get_vector(1).value()[0] == 0
    assert len(reads) == (1 if moments else 0)  # both feet in contact: one state read
