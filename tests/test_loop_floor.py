"""diagrams/studies/loop_floor.py: the plant with a Python hold that measures the foot wrench in
its own update (FootWrenchSensor.measure) holds the same wrench, to the bit, as the sensor
system beside the hold, on the same replayed torques (what makes its "inside" row the sensor's
work without its own system). No timing assertion."""

from pathlib import Path

import numpy as np
from script_modules import load_script

from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def _study():
    return load_script("diagrams/studies/loop_floor.py")


def test_the_hold_measures_the_wrench_the_sensor_system_samples():
    study = _study()
    scenario = load_scenario(ROOT / "diagrams" / "studies" / "zmp_walking_daqp.yaml")
    log = study.closed_loop(scenario, 0.3)
    replay = study._Replay(log, scenario.controller.period)
    held = {}
    for sensor in ("inside", "beside"):
        simulator, _, measuring = study.hold_diagram(scenario, log, replay, sensor)
        simulator.AdvanceTo(float(log.t[-1]))
        state = measuring.GetMyContextFromRoot(simulator.get_context()).get_discrete_state()
        if sensor == "inside":
            held[sensor] = state.get_vector(1).value().copy()  # the hold's second group
        else:
            held[sensor] = np.concatenate([state.get_vector(k).value() for k in (0, 1)])
    assert np.all(held["beside"][1:6:3] > 1.0)  # both feet loaded: the sums matter
    assert np.all(held["beside"][2:6:3] != 0.0)  # the moments too
    assert np.array_equal(held["inside"], held["beside"])
