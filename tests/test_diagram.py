"""Each scenario's diagram builds with its named subsystems and exported ports."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from pydrake.lcm import DrakeLcm

from drake_biped.diagram import build_diagram
from drake_biped.scenario import AtTime, PushConfig, load_scenario

DIAGRAMS = sorted((Path(__file__).parent.parent / "diagrams").glob("*.yaml"))


@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: p.stem)
def test_diagram_builds_with_named_ports(path):
    built = build_diagram(load_scenario(path))
    diagram = built.diagram
    for name in ("plant", "controller", "foot_wrench_sensor"):
        assert diagram.HasSubsystemNamed(name), name
    assert diagram.GetOutputPort("robot_state").size() == 18
    assert diagram.GetOutputPort("actuation").size() == 6
    assert diagram.GetOutputPort("foot_wrench").size() == 6
    assert "controller" in diagram.GetGraphvizString()


def test_push_injector_is_wired_when_a_push_is_set():
    scenario = load_scenario(DIAGRAMS[0])
    pushed = dataclasses.replace(
        scenario, push=PushConfig(force=100.0, trigger=AtTime(time=0.1), duration=0.05)
    )
    assert build_diagram(pushed).diagram.HasSubsystemNamed("push_injector")
    assert not build_diagram(scenario).diagram.HasSubsystemNamed("push_injector")


def test_meldis_visualization_builds_on_memq():
    built = build_diagram(load_scenario(DIAGRAMS[0]), visualize="meldis", lcm=DrakeLcm("memq://"))
    names = [s.get_name() for s in built.diagram.GetSystems()]
    assert any("drake_visualizer" in n or "lcm" in n.lower() for n in names), names


def test_bad_visualize_choice():
    with pytest.raises(ValueError, match="visualize must be one of"):
        build_diagram(load_scenario(DIAGRAMS[0]), visualize="vr")


@pytest.mark.slow
@pytest.mark.parametrize("path", DIAGRAMS, ids=lambda p: p.stem)
def test_every_scenario_runs_a_moment(path, tmp_path):
    from drake_biped.run import run_scenario

    scenario = dataclasses.replace(load_scenario(path), duration=0.05)
    result = run_scenario(scenario, tmp_path, progress=False, save_figures=False)
    assert not result.summary["fell"]
    assert result.summary["qp_failures"] == 0
    assert np.all(np.isfinite(result.log.u))


def test_foot_sensor_puts_the_standing_zmp_under_the_com():
    """50 ms of standing (the stand scenario, COM 3 cm ahead of the ankles): the ZMP of the
    measured foot wrenches, x_sole - My / Fz, lies under the COM (a static robot), and the
    feet carry its weight."""
    from pydrake.systems.analysis import Simulator

    built = build_diagram(load_scenario(Path(__file__).parent.parent / "diagrams" / "stand.yaml"))
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context)
    simulator.AdvanceTo(0.05)
    wrench = built.diagram.GetOutputPort("foot_wrench").Eval(context).reshape(2, 3)
    plant_context = built.plant.GetMyContextFromRoot(context)
    com_x = built.plant.CalcCenterOfMassPositionInWorld(plant_context)[0]
    soles = [
        built.plant.CalcRelativeTransform(
            plant_context, built.plant.world_frame(), built.plant.GetFrameByName(f"{leg}_sole")
        ).translation()[0]
        for leg in ("left", "right")
    ]
    fz = wrench[:, 1]
    zmp = np.sum(np.array(soles) * fz - wrench[:, 2]) / np.sum(fz)
    weight = built.plant.CalcTotalMass(plant_context) * 9.81
    assert np.sum(fz) == pytest.approx(weight, rel=0.02)
    assert zmp == pytest.approx(com_x, abs=3e-3)
    assert abs(com_x - soles[0]) > 0.02  # the moment is not zero: its sign matters
