"""The lean tick's shortcuts give the numbers of what they replace: the COM's terms from the mass
matrix and the Coriolis term against Drake's own, the CWF's values and derivatives in one pass
against cwf / cwf_dot / cwf_ddot, a block of phase outputs against add_phase row by row, and a
task input read once per tick."""

import numpy as np
import pytest
from conftest import moving_state
from pydrake.multibody.tree import JacobianWrtVariable

from drake_biped.control.outputs import OutputBuilder, Phase
from drake_biped.control.robot_model import RobotModel
from drake_biped.human_inspired.cwf import CwfWithDerivatives, cwf, cwf_ddot, cwf_dot
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.tasks.base import Tick


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_com_terms_from_the_mass_matrix_are_drakes(robot, seed):
    state = moving_state(robot, seed)
    snap = robot.evaluate(state)
    plant, ctx, world = robot.plant, robot.context, robot.plant.world_frame()
    kV = JacobianWrtVariable.kV
    plant.SetPositionsAndVelocities(ctx, state)
    J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, world, world)[::2]
    com_bias = plant.CalcBiasCenterOfMassTranslationalAcceleration(ctx, kV, world, world)[::2]
    bias = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
    np.testing.assert_allclose(snap.J_com, J_com, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(snap.com_Jdot_v, com_bias, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(snap.bias, bias, rtol=1e-12, atol=1e-10)


def test_the_human_model_passes_the_construction_check():
    RobotModel(DEFAULT_MODEL.replace("amber3.urdf", "amber3_human.urdf"))  # raises if it differs


@pytest.mark.parametrize("t", [0.0, 0.11, 0.37, 1.2])
def test_the_cwf_in_one_pass_is_the_three_functions(t):
    alpha = np.random.default_rng(3).normal(size=(5, 5))
    values = CwfWithDerivatives(alpha)(t)
    for row, f in zip(values, (cwf, cwf_dot, cwf_ddot), strict=True):
        np.testing.assert_array_equal(row, f(alpha, t))


def test_a_block_of_phase_outputs_is_add_phase_row_by_row(robot):
    state = moving_state(robot, 4)
    snap = robot.evaluate(state)
    rng = np.random.default_rng(5)
    J, y = rng.normal(size=(3, robot.nv)), rng.normal(size=3)
    targets = rng.normal(size=(3, 3))  # rows y_d, dy_d/dtau, d2y_d/dtau2
    phase = Phase(tau=0.2, J=rng.normal(size=robot.nv), Jdot_v=0.3)
    names = ("a", "b", "c")
    block = OutputBuilder(robot, snap).add_phases(names, y, J, 0.1, phase, targets).build()
    rows = OutputBuilder(robot, snap)
    for i, name in enumerate(names):
        rows.add_phase(name, y[i], J[i], 0.1, phase, tuple(targets[:, i]))
    rows = rows.build()
    assert block.names == rows.names
    for field in ("y", "y_d", "eta", "J", "bias"):
        np.testing.assert_array_equal(getattr(block, field), getattr(rows, field), err_msg=field)


class _CountingPort:
    def __init__(self, value):
        self.value, self.evals = value, 0

    def HasValue(self, context):
        return self.value is not None

    def Eval(self, context):
        self.evals += 1
        return self.value


class _Context:
    def get_time(self):
        return 0.5


def test_a_task_input_is_read_once_per_tick():
    ports = {"foot_wrench": _CountingPort(np.arange(6.0)), "com_reference": _CountingPort(None)}
    tick = Tick(ports, _Context(), None, np.zeros(0), {})
    for _ in range(3):
        np.testing.assert_array_equal(tick.input("foot_wrench"), np.arange(6.0))
        assert tick.input("com_reference") is None
    assert ports["foot_wrench"].evals == 1


class _Tracked:
    tracked = ("a", "b", "c", "d")

    def tracked_name(self, name):
        return name


@pytest.mark.parametrize(
    "names, actual",
    [(("b", "c"), [1, 2]), (("c", "a"), [2, 0]), (("a", "b", "c", "d"), [0, 1, 2, 3])],
)
def test_the_tracking_blocks_put_each_output_where_tracked_says(names, actual):
    from drake_biped.systems.qp_controller import QpController

    class Shell:
        task = _Tracked()

    values = np.zeros(12)
    blocks = QpController._tracking_blocks(Shell(), names)
    y = np.arange(1.0, len(names) + 1)
    values[blocks[0]], values[blocks[1]], values[blocks[2]] = y, 10 * y, 1.0
    expected = np.zeros(12)
    expected[actual] = y
    expected[[4 + i for i in actual]] = 10 * y
    expected[[8 + i for i in actual]] = 1.0
    np.testing.assert_array_equal(values, expected)


def test_the_com_block_is_com_x_then_com_z_and_a_reset_builder_starts_over(robot):
    snap = robot.evaluate(moving_state(robot, 7))
    x, z = (0.1, 0.2, 0.3), (0.7, -0.1, 0.4)
    rows = OutputBuilder(robot, snap).com_x(x).com_z(z).torso_pitch((0.0, 0.0, 0.0)).build()
    builder = OutputBuilder(robot)
    builder.reset(robot.evaluate(moving_state(robot, 8))).com(z, x).build()  # another stack
    block = builder.reset(snap).com(x, z).torso_pitch((0.0, 0.0, 0.0)).build()
    assert block.names == rows.names
    for field in ("y", "y_d", "eta", "J", "bias"):
        np.testing.assert_array_equal(getattr(block, field), getattr(rows, field), err_msg=field)
