import numpy as np
import pytest

from drake_biped.analysis.desired_joints import desired_configurations
from drake_biped.control.controller_io import MODES
from drake_biped.tasks.zmp_tracking import ZMP_TRACKED as TRACKED


def _tracking(snap, com_z_offset):
    k = len(TRACKED)
    row = np.zeros(3 * k)
    row[:3] = snap.com[0], snap.com[1], snap.torso_pitch
    row[k : k + 3] = snap.com[0], snap.com[1] + com_z_offset, 0.0
    row[2 * k : 2 * k + 3] = 1.0
    return row[None, :]


@pytest.mark.parametrize("offset", [0.0, -0.01])
def test_double_support_configuration_meets_the_desired_outputs(robot, stance_state, offset):
    q = stance_state[None, : robot.indices.nq]
    snap = robot.evaluate(stance_state)
    _, q_d = desired_configurations(
        robot, q, _tracking(snap, offset), TRACKED, np.array([MODES[("left", "right")]]), every=1
    )
    desired = robot.evaluate(np.concatenate([q_d[0], np.zeros(robot.nv)]))
    assert desired.com[1] == pytest.approx(snap.com[1] + offset, abs=1e-9)
    assert desired.com[0] == pytest.approx(snap.com[0], abs=1e-9)
    for leg in ("left", "right"):  # the soles stay put
        np.testing.assert_allclose(desired.soles[leg].pose, snap.soles[leg].pose, atol=1e-9)
    if offset:
        assert not np.allclose(q_d[0], q[0])
