"""The compiled bookkeeping (control/tick_kernels.py) gives the bits of the numpy code it
replaces: the standard stack (COM, torso pitch, swing sole) against the builder's calls one by
one, the outputs' rates against np.matmul, the finite check, the diagnostics' entries against
DIAGNOSTICS' definitions and the tracked outputs against the controller's blocks."""

import math

import numpy as np
import pytest
from conftest import moving_state

from drake_biped.control import tick_kernels
from drake_biped.control.controller_io import AT_LIMIT, DIAG, DIAGNOSTICS, MODES, RELAXED
from drake_biped.control.outputs import OutputBuilder
from drake_biped.model_params import LEGS


@pytest.mark.parametrize("com_x", [True, False])
@pytest.mark.parametrize("leg", [None, *LEGS])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_standard_stack_is_the_builders_calls_bit_for_bit(robot, leg, seed, com_x):
    snap = robot.evaluate(moving_state(robot, seed))
    rng = np.random.default_rng(10 + seed)
    tx, tz, tp = (tuple(rng.normal(size=3).tolist()) for _ in range(3))
    sole = tuple(rng.normal(size=3) for _ in range(3)) if leg else None
    calls = OutputBuilder(robot).reset(snap)
    calls = (calls.com(tx, tz) if com_x else calls.com_z(tz)).torso_pitch(tp)
    if not com_x:
        tx = None
    if leg:
        calls.sole(leg, *sole)
    expected = calls.build()
    fused = OutputBuilder(robot)
    fused.com_torso_sole(snap, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, "left", sole or _sole())
    stack = fused.com_torso_sole(snap, tx, tz, tp, leg, sole)  # reused arrays overwritten
    assert stack.names == expected.names and stack.num_rd1 == expected.num_rd1 == 0
    for field in ("y", "y_d", "eta", "J", "bias"):
        np.testing.assert_array_equal(getattr(stack, field), getattr(expected, field), field)


def _sole():
    return np.zeros(3), np.zeros(3), np.zeros(3)


def test_adding_after_the_standard_stack_leaves_its_names(robot, stance_state):
    builder = OutputBuilder(robot)
    snap = robot.evaluate(stance_state)
    stack = builder.com_torso_sole(snap, (0.0,) * 3, (1.0,) * 3, (0.0,) * 3)
    names = list(stack.names)
    builder.add("extra", 0.0, np.zeros(robot.nv), 0.0, (0.0, 0.0, 0.0)).build()
    assert stack.names == names
    assert builder.com_torso_sole(snap, (0.0,) * 3, (1.0,) * 3, (0.0,) * 3).names == names


@pytest.mark.parametrize("k", [1, 2, 3, 6])
def test_the_rates_are_np_matmuls_bits(k):
    rng = np.random.default_rng(k)
    for _ in range(200):
        J = rng.normal(size=(k, 11)) * 10.0 ** rng.integers(-3, 3, size=(k, 11))
        v = rng.normal(size=11)
        ours, numpy = np.empty(k), np.empty(k)
        tick_kernels.matvec(J, v, ours)
        np.matmul(J, v, out=numpy)
        if tick_kernels.HAVE_BLAS:
            np.testing.assert_array_equal(ours, numpy)
        else:
            np.testing.assert_allclose(ours, numpy, rtol=1e-14, atol=1e-14)


def test_the_rates_of_a_strided_vector_are_j_v():
    rng = np.random.default_rng(0)
    J, v = rng.normal(size=(3, 5)), rng.normal(size=10)[::2]
    out = np.empty(3)
    tick_kernels.matvec(J, v, out)
    np.testing.assert_allclose(out, J @ v, rtol=1e-14)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_the_finite_check_finds_any_non_finite_entry(bad):
    x = np.ones(22)
    assert tick_kernels.all_finite(x)
    for i in (0, 7, 21):
        y = x.copy()
        y[i] = bad
        assert not tick_kernels.all_finite(y)


@pytest.mark.parametrize("ok", [True, False])
@pytest.mark.parametrize("stance", list(MODES))
def test_the_diagnostics_kernel_writes_every_entry(ok, stance):
    diag = np.full(len(DIAGNOSTICS), 7.0)
    tick_kernels.write_diagnostics(diag, ok, 2.5e-5, 3.0, 0.25, MODES[stance], 4, True, 1e-4, True)
    expected = {
        "qp_ok": float(ok),
        "qp_solve_time": 2.5e-5,
        "tick_time": 1e-4,
        "clf_value": 3.0,
        "clf_relaxation": 0.25 if ok else 0.0,
        "num_failures": 7.0 + (not ok),
        "mode": MODES[stance],
        "qp_iterations": 4.0,
        "late_touchdown": 1.0,
        "relaxed_at_torque_limit": float(ok),
    }
    assert set(expected) == set(DIAGNOSTICS)
    for name, value in expected.items():
        assert diag[DIAG[name]] == value, name


def test_the_tracking_kernel_fills_the_three_blocks():
    values = np.full(12, 5.0)
    tick_kernels.fill_tracking(values, np.array([1.0, 2.0]), np.array([3.0, 4.0]), 1, 4)
    np.testing.assert_array_equal(values, [0, 1, 2, 0, 0, 3, 4, 0, 0, 1, 1, 0])


def test_a_torque_at_its_limit_is_found_within_the_margin():
    limits = np.array([30.0, 30.0, 71.5])
    for u, expected in (
        ([0.0, 29.0, -71.0], False),
        ([0.0, -29.9995, 0.0], True),  # within AT_LIMIT of -30
        ([0.0, 0.0, 71.5], True),
        ([31.0, 0.0, 0.0], True),
    ):
        u = np.array(u)
        numpy = bool(np.max(np.abs(u) - (limits - AT_LIMIT)) >= 0.0)
        assert tick_kernels.any_at_limit(u, limits, AT_LIMIT) == numpy == expected


class _Port:
    """A task input port stand-in: HasValue and Eval of a fixed value (None: not connected)."""

    def __init__(self, value):
        self.value = value

    def HasValue(self, context):  # noqa: N802 (Drake's name)
        return self.value is not None

    def Eval(self, context):  # noqa: N802
        return np.array(self.value, dtype=float)


class _Context:
    def __init__(self, t):
        self.t = t

    def get_time(self):
        return self.t


@pytest.mark.parametrize("first_swing", ["right", "left"])
def test_the_walk_plan_is_the_separate_calls_bit_for_bit(robot, first_swing):
    """ZmpTrackingTask.plan (tick_kernels.walk_plan) against capture_com, ScheduledContact's
    decide, swing_target and remember and OutputBuilder.com_torso_sole, as the task called
    them: stance, swing, caps, late, the stack's arrays and the memory, to the bit, over every
    phase with each foot loaded or no measurement, each memory of the last step, with and
    without a COM reference, a first tick and a later one."""
    from drake_biped.control.clf_qp import ClfQpConfig
    from drake_biped.planning.gait import GaitConfig, GaitSchedule
    from drake_biped.tasks.base import Tick
    from drake_biped.tasks.stand import capture_com
    from drake_biped.tasks.zmp_tracking import ScheduledContact, ZmpTrackingTask

    schedule = GaitSchedule(GaitConfig(num_steps=2, first_swing=first_swing), 0.013, -0.021)
    task = ZmpTrackingTask(schedule)
    config = ClfQpConfig(torque_limit=30.0)
    task.build(robot, config, 0.001)
    contact = ScheduledContact(schedule, task.switching, robot, config)  # the oracle's
    builder = OutputBuilder(robot)
    rng = np.random.default_rng(3)
    loads = [None, [0, 100, 0, 0, 0, 0], [0, 0, 0, 0, 100, 0], [0, 60, 0, 0, 60, 0]]
    seen = set()
    for k, t in enumerate(np.linspace(-0.05, schedule.end_time + 0.2, 400).tolist()):
        snap = robot.evaluate(moving_state(robot, k % 5), reuse=True)
        index = schedule.phase(t).index
        for wrench in loads:
            for confirmed in (-1, index - 1, index):
                reference = None if k % 3 == 0 else rng.normal(size=3).tolist()
                memory = np.array([np.nan, np.nan, confirmed, t - rng.uniform(0.0, 0.3)])
                if k % 2:
                    memory[:2] = rng.normal(size=2)
                ports = {"foot_wrench": _Port(wrench), "com_reference": _Port(reference)}
                want_memory = memory.copy()
                tick = Tick(ports, _Context(t), snap, want_memory, {})
                x0, z0 = capture_com(task, tick)
                decision = contact.decide(task, tick)
                com_x = reference if reference is not None else (x0, 0.0, 0.0)
                target = contact.swing_target(t, decision)
                want = builder.com_torso_sole(
                    snap, com_x, (z0, 0.0, 0.0), (0.0, 0.0, 0.0), decision.swing, target
                )
                contact.remember(task, tick, decision)
                plan = task.plan(Tick(ports, _Context(t), snap, memory, {}))
                got = plan.problem
                assert got.stance == decision.stance and plan.late == decision.late
                assert got.fz_max == decision.fz_max and got.outputs.names == want.names
                for field in ("y", "y_d", "eta", "J", "bias"):
                    np.testing.assert_array_equal(getattr(got.outputs, field), getattr(want, field))
                np.testing.assert_array_equal(memory, want_memory)
                seen.add((decision.stance, decision.late))
    assert len(seen) == 5  # supported, each stance on time and late


@pytest.mark.parametrize("ok", [True, False])
@pytest.mark.parametrize("at_limit", [True, False])
@pytest.mark.parametrize("start", [0, 1, -1])
def test_finish_tick_is_the_shells_separate_writes(ok, at_limit, start):
    """tick_kernels.finish_tick against the writes QpController._tick made one by one (the
    torques and warm start on a good solve, fill_tracking, the diagnostics as DIAGNOSTICS
    defines them, relaxed_at_torque_limit: delta above RELAXED with a torque within AT_LIMIT of
    its limit), to the bit; start < 0 leaves output_tracking as it was."""
    rng = np.random.default_rng(7 + start)
    nu, nz, k, nd = 6, 8, 6, len(DIAGNOSTICS)
    starts = {"u": 0, "diag": nu, "tracking": nu + nd, "warm": nu + nd + 3 * k + 2}
    x = rng.normal(size=starts["warm"] + nz)
    blocks = np.array([starts[n] for n in ("u", "warm", "tracking", "diag")] + [nu, nz, k, nd])
    limits = np.full(nu, 30.0)
    u, z = rng.normal(size=nu), rng.normal(size=nz)
    if at_limit:
        u[2] = -30.0 + 0.5 * AT_LIMIT
    y, y_d = rng.normal(size=3), rng.normal(size=3)
    delta, V = 0.25, 3.0
    want = x.copy()
    if ok:
        want[:nu], want[starts["warm"] :] = u, z
    if start >= 0:
        want[nu + nd : nu + nd + 3 * k] = 0.0
        for b, values in enumerate((y, y_d, np.ones(3))):
            want[nu + nd + b * k + start : nu + nd + b * k + start + 3] = values
    limit = ok and delta > RELAXED and bool(np.any(np.abs(u) >= limits - AT_LIMIT))
    diag = want[nu : nu + nd]
    entries = {
        "qp_ok": float(ok),
        "qp_solve_time": 2.5e-5,
        "tick_time": 0.0,  # the caller's
        "clf_value": V,
        "clf_relaxation": delta if ok else 0.0,
        "num_failures": diag[DIAG["num_failures"]] + (not ok),
        "mode": MODES[("left",)],
        "qp_iterations": 4.0,
        "late_touchdown": 1.0,
        "relaxed_at_torque_limit": float(limit),
    }
    for name, value in entries.items():
        diag[DIAG[name]] = value
    tick_kernels.finish_tick(
        x, blocks, y, y_d, start, u, z, limits, ok, 2.5e-5, V, delta, MODES[("left",)], 4,
        True, RELAXED, AT_LIMIT,
    )  # fmt: skip
    np.testing.assert_array_equal(x, want)
    assert x[nu + DIAG["relaxed_at_torque_limit"]] == float(ok and at_limit)
