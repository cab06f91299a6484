"""The compiled planar kernel (control/planar_dynamics.py) gives Drake's terms: M, H, the COM
and the soles' J, Jdot v and positions, on random states of both models and of a model with a
model error, through RobotModel and as a PlanarTree built directly on a plant (so a kernel fault
fails on a number, not only through RobotModel's construction check, which falls back to Drake's
calls with a warning), and with the actuators' reflected inertia set (the shipped models set
none); a model it does not support keeps Drake's calls."""

import warnings

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from drake_biped.control.planar_dynamics import PlanarTree, UnsupportedModel
from drake_biped.control.robot_model import RobotModel
from drake_biped.fault_injection import apply_model_error
from drake_biped.model_params import LEGS
from drake_biped.plant import DEFAULT_MODEL, MODELS_DIR, SOLE_FRAMES, make_control_plant
from drake_biped.scenario import Faults

HUMAN = DEFAULT_MODEL.replace("amber3.urdf", "amber3_human.urdf")
MODEL_ERROR = Faults(torso_mass_error=0.2, com_offset_x=0.02, com_offset_z=-0.015)


def _robot(kind: str) -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a fallback to Drake's calls warns: fail on it here
        robot = RobotModel(HUMAN if kind == "human" else DEFAULT_MODEL, compiled=True)
        if kind == "model error":
            apply_model_error(robot, MODEL_ERROR)  # after construction, as controller_robot
        return robot


@pytest.fixture(scope="module", params=["amber3", "human", "model error"])
def robot(request):
    return _robot(request.param)


def _random_states(plant, count: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, plant.num_positions())
        q[:2] = rng.uniform(-2.0, 2.0, 2)  # the base's x, z [m]
        yield np.concatenate([q, rng.normal(0.0, 3.0, plant.num_velocities())])


def _close(actual, expected, what):
    scale = max(1.0, np.abs(expected).max())
    assert np.abs(actual - expected).max() <= 1e-12 * scale, what


def test_the_kernel_snapshot_is_drakes_on_random_states(robot):
    assert robot.kernel is not None
    for state in _random_states(robot.plant, 40):
        ours, drakes = robot.evaluate(state), robot._evaluate_plant(state)
        for field in ("M", "bias", "com", "J_com", "com_Jdot_v", "J_soles", "Jdot_v_soles"):
            _close(getattr(ours, field), getattr(drakes, field), field)
        for leg in LEGS:
            for field in ("pose", "J", "Jdot_v"):
                _close(getattr(ours.soles[leg], field), getattr(drakes.soles[leg], field), field)
        assert ours.torso_pitch == drakes.torso_pitch
        assert ours.torso_pitch_rate == drakes.torso_pitch_rate
        np.testing.assert_array_equal(ours.q, drakes.q)
        np.testing.assert_array_equal(ours.v, drakes.v)


def _check_against_plant(plant, context, tree=None, seed=11):
    """A PlanarTree's terms (`tree`, or one built here on `plant` and `context`: no RobotModel
    between, so no fallback to Drake's calls hides a kernel fault) against the plant's own
    calls at random states."""
    frames = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
    tree = PlanarTree(plant, context, frames) if tree is None else tree
    world, kV = plant.world_frame(), JacobianWrtVariable.kV
    for state in _random_states(plant, 8, seed):
        M, bias, com, J_com, com_bias, J, Jdv, poses = tree.evaluate(state)
        plant.SetPositionsAndVelocities(context, state)
        _close(M, plant.CalcMassMatrix(context), "M")
        H = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        _close(bias, H, "C v - tau_g")
        _close(com, plant.CalcCenterOfMassPositionInWorld(context)[::2], "com")
        Jc = plant.CalcJacobianCenterOfMassTranslationalVelocity(context, kV, world, world)
        _close(J_com, Jc[::2], "J_com")
        bc = plant.CalcBiasCenterOfMassTranslationalAcceleration(context, kV, world, world)
        _close(com_bias, bc[::2], "Jdot_com v")
        for i, frame in enumerate(frames):
            Js = plant.CalcJacobianSpatialVelocity(context, kV, frame, [0, 0, 0], world, world)
            _close(J[3 * i : 3 * i + 3], Js[[3, 5, 1]], f"J of {frame.name()}")
            a = plant.CalcBiasSpatialAcceleration(context, kV, frame, [0, 0, 0], world, world)
            _close(Jdv[3 * i : 3 * i + 3], np.r_[a.translational()[::2], a.rotational()[1]], "Jdv")
            X = plant.CalcRelativeTransform(context, world, frame)
            _close(poses[i, :2], X.translation()[::2], "sole position")
            R = X.rotation().matrix()  # R_y(-pitch): the pitch turns about -y
            _close(np.array([np.cos(poses[i, 2]), -np.sin(poses[i, 2])]), R[0, ::2], "pitch")


def test_the_kernel_terms_are_drakes_own_calls(robot):
    """Against the plant's calls (not the snapshot's M_xz-based COM terms)."""
    _check_against_plant(robot.plant, robot.context, robot.kernel)


def test_a_planar_tree_built_directly_is_the_plants_terms(robot):
    _check_against_plant(robot.plant, robot.context)


def test_the_actuators_reflected_inertia_enters_m_as_drakes_does():
    plant = make_control_plant(DEFAULT_MODEL)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(2)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        actuator.SetRotorInertia(context, float(rng.uniform(1e-5, 1e-4)))
        actuator.SetGearRatio(context, float(rng.uniform(20.0, 100.0)))
    assert (
        min(
            plant.get_joint_actuator(i).calc_reflected_inertia(context)
            for i in plant.GetJointActuatorIndices()
        )
        > 0.0
    )
    _check_against_plant(plant, context)


def test_the_model_error_reaches_the_kernel_and_the_com_terms():
    wrong, true = _robot("model error"), _robot("amber3")
    state = next(_random_states(true.plant, 1))
    assert not np.allclose(wrong.evaluate(state).M, true.evaluate(state).M)
    plant, ctx, world = wrong.plant, wrong.context, wrong.plant.world_frame()
    plant.SetPositionsAndVelocities(ctx, state)
    kV = JacobianWrtVariable.kV
    J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, world, world)[::2]
    _close(wrong.evaluate(state).J_com, J_com, "J_com with the torso's mass changed")


def test_a_parameter_change_flows_through_parameters_changed():
    robot = _robot("amber3")
    state = next(_random_states(robot.plant, 1))
    foot = robot.plant.GetBodyByName("left_foot")
    foot.SetMass(robot.context, 3.0 * foot.get_mass(robot.context))
    stale = robot.evaluate(state).M
    robot.parameters_changed()
    assert not np.allclose(robot.evaluate(state).M, stale)
    _close(robot.evaluate(state).M, robot._evaluate_plant(state).M, "M after the change")


def test_an_unsupported_model_keeps_drakes_calls(tmp_path):
    urdf = (MODELS_DIR / "amber3.urdf").read_text()
    knee = '<origin xyz="0 0 -0.4064"/><axis xyz="0 -1 0"/>'
    assert knee in urdf
    path = tmp_path / "tilted_knee.urdf"
    path.write_text(urdf.replace(knee, '<origin xyz="0 0 -0.4064"/><axis xyz="1 0 0"/>', 1))
    plant = make_control_plant(str(path))
    with pytest.raises(UnsupportedModel, match="axis"):
        PlanarTree(plant, plant.CreateDefaultContext(), [])
    with pytest.warns(UserWarning, match="Drake's calls"):
        robot = RobotModel(str(path), compiled=True)
    assert robot.kernel is None
    state = next(_random_states(robot.plant, 1))
    _close(robot.evaluate(state).M, robot._evaluate_plant(state).M, "M")


def test_the_default_and_compiled_false_keep_drakes_calls():
    from drake_biped.control import robot_model

    assert (RobotModel(DEFAULT_MODEL).kernel is None) == (not robot_model.COMPILED_DYNAMICS)
    assert RobotModel(DEFAULT_MODEL, compiled=False).kernel is None


def test_sole_frames_follow_the_order_given():
    robot = _robot("amber3")
    frames = [robot.plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in reversed(LEGS)]
    tree = PlanarTree(robot.plant, robot.context, frames)
    state = next(_random_states(robot.plant, 1))
    *_, J, Jdv, poses = tree.evaluate(state)
    snap = robot.evaluate(state)
    _close(J, np.vstack([snap.J_soles[3:], snap.J_soles[:3]]), "J")
    _close(Jdv, np.concatenate([snap.Jdot_v_soles[3:], snap.Jdot_v_soles[:3]]), "Jdot v")
    _close(poses[0], snap.soles["right"].pose, "right sole")


def test_the_snapshot_arrays_keep_drakes_layouts(robot):
    """The compiled kernels' signatures take the snapshot's arrays (M in Fortran order, as
    Drake returns it): the same layouts, or numba compiles new overloads in the first tick."""
    state = next(_random_states(robot.plant, 1))
    ours, drakes = robot.evaluate(state), robot._evaluate_plant(state)
    for field in ("M", "J_com", "J_soles", "bias", "com_Jdot_v", "Jdot_v_soles"):
        a, b = getattr(ours, field), getattr(drakes, field)
        assert (a.flags.c_contiguous, a.flags.f_contiguous) == (
            b.flags.c_contiguous,
            b.flags.f_contiguous,
        ), field


@pytest.mark.parametrize("size", [17, 19, 20])
def test_a_state_of_the_wrong_size_raises_on_the_kernel_path(size):
    """The kernel indexes without bounds checks: a wrong size would read or write out of
    bounds (review: 17 entries aborted the process), so evaluate refuses it as Drake does."""
    robot = RobotModel(DEFAULT_MODEL, compiled=True)
    assert robot.kernel is not None
    with pytest.raises(ValueError, match="shape"):
        robot.evaluate(np.zeros(size))


def _with_prismatic_shin(urdf: str) -> str:
    """amber3.urdf with a slider between the left shin and the ankle: a prismatic joint along
    a tilted axis in the x-z plane, its frame on the shin turned about y, a link with mass."""
    ankle = '<parent link="left_shin"/><child link="left_foot"/>'
    assert ankle in urdf
    slider = """
  <link name="left_slide">
    <inertial><origin xyz="0.01 0 -0.03" rpy="0 0.2 0"/><mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="left_slider" type="prismatic">
    <parent link="left_shin"/><child link="left_slide"/>
    <origin xyz="0.02 0.01 -0.3" rpy="0 0.3 0"/><axis xyz="0.6 0 -0.8"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="10"/>
  </joint>
"""
    urdf = urdf.replace(ankle, '<parent link="left_slide"/><child link="left_foot"/>')
    return urdf.replace("</robot>", slider + "</robot>")


def test_a_prismatic_joint_below_the_base_is_the_plants_terms():
    """PlanarTree's prismatic links below the base (the kernel's d . F, d . (y x h) and
    m d_i . d_k terms, the Coriolis 2 w x d q' across the slider, a sole carried by it) against
    the plant's calls, on a model no robot ships: a slider in the left shin."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(time_step=0.0)
    urdf = _with_prismatic_shin((MODELS_DIR / "amber3.urdf").read_text())
    Parser(plant).AddModelsFromString(urdf, "urdf")
    plant.Finalize()
    context = plant.CreateDefaultContext()
    slider = plant.GetJointByName("left_slider")
    assert slider.type_name() == "prismatic" and plant.num_velocities() == 10
    tree = PlanarTree(plant, context, [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS])
    prismatic = [k for k, row in enumerate(tree.links_i) if row[1] == 0]
    assert len(prismatic) == 3  # the base's x and z, and the slider below the base
    _check_against_plant(plant, context, tree)


def test_a_reused_snapshot_is_the_new_one_s_numbers_in_the_model_s_arrays(robot):
    """evaluate(reuse=True) (the controller's tick) fills the model's own snapshot in place:
    the same object and arrays every call, the numbers of a new snapshot's; a new snapshot
    (reuse=False) keeps its numbers when the model evaluates another state."""
    first, second = _random_states(robot.plant, 2, seed=3)
    kept = robot.evaluate(first)
    reused = robot.evaluate(first, reuse=True)
    M = reused.M
    assert robot.evaluate(second, reuse=True) is reused and reused.M is M
    fresh = robot.evaluate(second)
    assert fresh is not reused and not np.shares_memory(fresh.M, reused.M)
    for field in ("q", "v", "M", "bias", "com", "J_com", "com_Jdot_v", "J_soles", "Jdot_v_soles"):
        np.testing.assert_array_equal(getattr(reused, field), getattr(fresh, field), field)
    for leg in LEGS:
        np.testing.assert_array_equal(reused.soles[leg].pose, fresh.soles[leg].pose)
    assert (reused.torso_pitch, reused.torso_pitch_rate) == (
        fresh.torso_pitch,
        fresh.torso_pitch_rate,
    )
    again = robot.evaluate(first)
    for field in ("q", "M", "bias", "J_soles"):  # untouched by the evaluations since
        np.testing.assert_array_equal(getattr(kept, field), getattr(again, field), field)
