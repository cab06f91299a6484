"""What the mutation round of the compiled core (tests/mutation/mutants.py COMPILED_MUTANTS,
docs/mutation.md) found unguarded: a tick's QP data must not depend on the ticks before it
(the kernels write into arrays kept per contact mode)."""

import numpy as np

from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder


def _qp(robot):
    cfg = ClfQpConfig()
    return ClfQp(cfg, robot.B, {BOTH: 3, ("left",): 6}, torque_limits=robot.torque_limits(80.0))


def _problem(robot, snap, fz_max):
    builder = OutputBuilder(robot, snap).com_x((snap.com[0] + 0.01, 0.0, 0.0))
    builder.com_z((snap.com[1] - 0.005, 0.0, 0.0))
    outputs = builder.torso_pitch((snap.torso_pitch, 0.0, 0.0)).build()
    return ClfProblem(BOTH, outputs, fz_max)


def test_a_tick_s_qp_data_do_not_depend_on_the_ticks_before(robot, stance_state):
    """Each tick of a sequence (a cap on one sole, on the other, none, a moving robot) gives the
    QP data a fresh ClfQp gives on that tick alone: no cap, scale or row left over."""
    moving = stance_state.copy()
    moving[-robot.nv :] = np.linspace(-0.3, 0.4, robot.nv)
    ticks = [
        (stance_state, {"left": 20.0}),
        (stance_state, None),
        (moving, {"right": 35.0}),
        (moving, {}),
        (stance_state, {"left": np.inf, "right": 50.0}),
        (stance_state, None),
    ]
    kept = _qp(robot)
    for i, (state, fz_max) in enumerate(ticks):
        snap = robot.evaluate(state)
        got = kept.assemble(snap, _problem(robot, snap, fz_max))
        want = _qp(robot).assemble(snap, _problem(robot, snap, fz_max))
        for key in ("H", "f", "A", "lb", "ub"):
            np.testing.assert_array_equal(getattr(got, key), getattr(want, key), err_msg=(i, key))
