"""Model facts of AMBER 3 (parameter sets A and B of AMBER3.md)."""

import numpy as np
import pytest

from drake_biped.model_params import AMBER3, AMBER3_HUMAN, MODELS_DIR, make_urdf
from drake_biped.plant import JOINT_NAMES, effort_limits, make_control_plant


@pytest.mark.parametrize(
    "url, mass",
    [
        ("package://drake_biped/amber3.urdf", 28.181),
        ("package://drake_biped/amber3_human.urdf", 79.776),
    ],
)
def test_total_mass_and_sizes(url, mass):
    plant = make_control_plant(url)
    context = plant.CreateDefaultContext()
    assert plant.CalcTotalMass(context) == pytest.approx(mass, abs=1e-3)
    assert plant.num_positions() == plant.num_velocities() == 9
    assert plant.num_actuators() == 6


def test_joint_and_link_names():
    plant = make_control_plant("package://drake_biped/amber3.urdf")
    for name in JOINT_NAMES:
        assert plant.HasJointNamed(name)
    links = ["torso"] + [f"{s}_{b}" for s in ("left", "right") for b in ("thigh", "shin", "foot")]
    for link in links:
        assert plant.HasBodyNamed(link)
    assert plant.GetJointByName("base").type_name() == "planar"
    assert list(plant.GetActuatorNames(add_model_instance_prefix=False)) == [
        f"{j}_motor" for j in JOINT_NAMES
    ]
    np.testing.assert_allclose(effort_limits(plant), AMBER3.torque_limit)


def test_planar_base_coordinates_are_x_z_pitch():
    plant = make_control_plant("package://drake_biped/amber3.urdf")
    context = plant.CreateDefaultContext()
    q = np.zeros(9)
    q[:3] = [0.2, 0.9, 0.1]
    plant.SetPositions(context, q)
    X = plant.GetBodyByName("torso").EvalPoseInWorld(context)
    np.testing.assert_allclose(X.translation(), [0.2, 0.0, 0.9], atol=1e-12)
    # A positive planar angle turns about -y: the torso's x axis tips toward +z.
    assert X.rotation().matrix()[2, 0] == pytest.approx(np.sin(0.1))


@pytest.mark.parametrize("params", [AMBER3, AMBER3_HUMAN])
def test_committed_urdf_matches_parameter_table(params):
    path = MODELS_DIR / f"{params.name}.urdf"
    assert path.read_text() == make_urdf(params), "run `make models` and commit models/"


def test_readme_parameter_table_matches_the_model():
    from drake_biped.model_params import parameter_table_markdown

    readme = (MODELS_DIR.parent / "README.md").read_text()
    assert parameter_table_markdown() in readme, "regenerate the README's parameter table"
