"""What the mutation round and review of the compiled core (tests/mutation/mutants.py
COMPILED_MUTANTS, docs/mutation.md) found unguarded: a tick's QP data must not depend on the
ticks before it (the kernels write into arrays kept per contact mode); DAQP's result struct
read as laid out; the daqp.solve path of another daqp version."""

from pathlib import Path

import daqp
import numpy as np
import pytest

from drake_biped.bench.qp_backends import load_qps
from drake_biped.control import compiled
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.qp import ParametricQp

SNAPSHOTS = load_qps(Path(__file__).parent / "data" / "qp_snapshots.npz")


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


@pytest.mark.skipif(not compiled.HAVE_DAQP, reason="another daqp than 0.11: daqp.solve only")
def test_the_compiled_daqp_call_reads_daqp_solve_s_iterations_and_a_solve_time():
    """The result struct's layout as assumed (the exit flag, the iteration count, the solve
    time): DAQP's own counts as daqp.solve reports them, a solve time within the call's wall."""
    for qp in SNAPSHOTS[:40]:
        p = ParametricQp(*qp.key(), solver="daqp", fallback=None)
        p.update(*qp.update_args())
        H, f, A, lb, ub, _ = p._scaled
        _, _, exitflag, info = daqp.solve(H, f, A, ub, lb, p._sense.copy())
        result = p.solve(np.full(qp.key()[0], np.nan))  # cold, as daqp.solve above
        assert exitflag == 1 and result.status == "kSolutionFound"
        assert result.iterations == info["iterations"]
        assert 0.0 < result.solve_time <= result.wall_time


def test_with_another_daqp_the_qps_go_through_daqp_solve(monkeypatch):
    """HAVE_DAQP False (a daqp other than 0.11, whose structs are not assumed): daqp.solve,
    the same solutions as the compiled call."""
    compiled_x = {}
    for i, qp in enumerate(SNAPSHOTS[:40]):
        compiled_x[i] = _solve(qp).x
    monkeypatch.setattr(compiled, "HAVE_DAQP", False)
    for i, qp in enumerate(SNAPSHOTS[:40]):
        p, result = _solve(qp, keep=True)
        assert p._daqp is None and result.ok
        np.testing.assert_allclose(result.x, compiled_x[i], rtol=1e-9, atol=1e-9)


def _solve(qp, keep=False):
    p = ParametricQp(*qp.key(), solver="daqp", fallback=None)
    p.update(*qp.update_args())
    result = p.solve()
    return (p, result) if keep else result


def test_a_nan_in_the_qp_data_is_not_reported_solved_and_falls_back():
    """DAQP reports exit flag 1 on a QP whose f holds a NaN, with a NaN in x: not ok, and
    the fallback is tried (and counted)."""
    H, f, A = np.eye(2), np.array([np.nan, 0.0]), np.array([[1.0, 1.0]])
    for fallback in (None, "clarabel"):
        p = ParametricQp(2, 1, 0, "daqp", fallback=fallback)
        p.update(H, f, A, np.array([-1.0]), np.array([1.0]))
        result = p.solve()
        assert not result.ok
        if fallback is None:
            assert not result.fallback and np.all(np.isnan(result.x))
        else:
            assert result.fallback and p.num_fallbacks == 1
