"""Contact switching: the schedule, confirmed by the plant's measured foot forces."""

import numpy as np
import pytest

from drake_biped.control.contact_mode import (
    BOTH,
    NO_CONFIRMED_STEP,
    ContactSwitchConfig,
    decide,
    swing_target,
)
from drake_biped.planning.gait import GaitConfig, GaitSchedule

WEIGHT, F_MIN = 276.0, 5.0
CFG = ContactSwitchConfig()


@pytest.fixture(scope="module")
def schedule():
    # DS [0, 1), SS right swing [1, 3), DS [3, 4), SS left swing [4, 6), ...
    return GaitSchedule(GaitConfig(num_steps=2, first_swing="right"), 0.0, 0.0)


def _decide(schedule, t, on_ground, confirmed=NO_CONFIRMED_STEP, touchdown=0.0):
    return decide(schedule, t, on_ground, confirmed, touchdown, CFG, WEIGHT, F_MIN)


def test_schedule_alone(schedule):
    assert _decide(schedule, 0.5, None).stance == BOTH
    single = _decide(schedule, 2.0, None)
    assert single.stance == ("left",) and single.swing == "right"
    assert _decide(schedule, 3.5, None).stance == BOTH


def test_early_touchdown_switches_to_double_support_and_is_remembered(schedule):
    both = {"left": True, "right": True}
    # Early in the swing a measured force on the swing foot is lift-off, not touchdown.
    assert _decide(schedule, 1.2, both).stance == ("left",)
    early = _decide(schedule, 2.8, both)
    assert early.stance == BOTH and early.confirmed_step == 1
    # Remembered: a bounce that lifts the foot does not bring single support back.
    bounce = _decide(schedule, 2.9, {"left": True, "right": False}, early.confirmed_step)
    assert bounce.stance == BOTH


def test_late_touchdown_keeps_swinging_then_gives_up(schedule):
    airborne = {"left": True, "right": False}
    late = _decide(schedule, 3.05, airborne)
    assert late.stance == ("left",) and late.swing == "right" and late.late
    p, v, a = swing_target(schedule, 3.05, late, CFG)
    np.testing.assert_allclose(p, [0.1, -CFG.late_press_depth, 0.0])
    np.testing.assert_allclose(v, 0.0)
    landed = _decide(schedule, 3.1, {"left": True, "right": True})
    assert landed.stance == BOTH and landed.confirmed_step == 1
    timed_out = _decide(schedule, 3.0 + CFG.late_timeout + 0.01, airborne)
    assert timed_out.stance == BOTH and not timed_out.late


def test_normal_force_caps_unload_before_liftoff_and_load_after_touchdown(schedule):
    on = {"left": True, "right": True}
    mid = _decide(schedule, 0.5, on)
    assert np.isinf(mid.fz_max["right"]) or mid.fz_max["right"] >= WEIGHT
    end = _decide(schedule, 1.0 - 1e-6, on)
    assert end.fz_max["right"] == pytest.approx(F_MIN, abs=0.1)  # about to lift
    assert np.isinf(end.fz_max["left"])
    landing = _decide(schedule, 3.0 + 1e-6, on, confirmed=1, touchdown=3.0)
    assert landing.fz_max["right"] == pytest.approx(F_MIN, abs=0.1)  # just landed
    later = _decide(schedule, 3.0 + CFG.load_time, on, confirmed=1, touchdown=3.0)
    assert later.fz_max["right"] == pytest.approx(WEIGHT)


def test_load_ramps_from_the_confirmed_touchdown_early_or_late(schedule):
    on = {"left": True, "right": True}
    half = 0.5 * (F_MIN + WEIGHT)
    # Early: seen at 2.8 s in single support; the ramp runs from there, across the phase change.
    early = _decide(schedule, 2.8, on)
    assert early.touchdown_time == 2.8
    assert early.fz_max["right"] == pytest.approx(F_MIN)
    mid = _decide(schedule, 2.8 + CFG.load_time / 2, on, early.confirmed_step, 2.8)
    assert mid.fz_max["right"] == pytest.approx(half)
    after = _decide(schedule, 3.0 + 1e-6, on, early.confirmed_step, 2.8)
    assert after.fz_max["right"] == pytest.approx(WEIGHT)  # no drop at the scheduled switch
    # Late: seen at 3.2 s; the ramp starts there, not at the scheduled 3.0 s.
    late = _decide(schedule, 3.2, on)
    assert late.confirmed_step == 1 and late.touchdown_time == 3.2
    assert late.fz_max["right"] == pytest.approx(F_MIN)
    late_mid = _decide(schedule, 3.2 + CFG.load_time / 2, on, 1, 3.2)
    assert late_mid.fz_max["right"] == pytest.approx(half)


@pytest.mark.parametrize(
    "field, value", [("load_time", 0.0), ("early_fraction", 1.0), ("late_timeout", -1.0)]
)
def test_bad_switching_config(field, value):
    with pytest.raises(ValueError, match=field):
        ContactSwitchConfig(**{field: value})


def test_on_ground_reads_the_normal_forces():
    from drake_biped.control.contact_mode import on_ground

    assert on_ground(None, CFG) is None
    wrench = np.array([0.0, CFG.contact_force + 1, 0.0, 5.0, CFG.contact_force - 1, 3.0])
    assert on_ground(wrench, CFG) == {"left": True, "right": False}


def test_early_touchdown_is_read_on_the_swing_foot(schedule):
    """Late in the swing, the stance foot on the ground and the swing foot in the air: still
    single support (the stance foot's force says nothing about a touchdown)."""
    swinging = _decide(schedule, 2.8, {"left": True, "right": False})
    assert swinging.stance == ("left",) and swinging.swing == "right"
    assert swinging.confirmed_step == NO_CONFIRMED_STEP


@pytest.mark.parametrize("first_swing", ["right", "left"])
def test_the_compiled_decision_and_swing_target_are_decide_s_and_swing_target_s(first_swing):
    """contact_mode.walk_contact (ScheduledContact's one call a tick) against `decide` and
    `swing_target`, bit for bit: every phase, its boundaries, before the start and past the
    end, without a measurement and with each foot loaded, each memory of the last step."""
    from drake_biped.control import contact_mode as cm

    schedule = GaitSchedule(GaitConfig(num_steps=3, first_swing=first_swing), 0.013, -0.021)
    table = cm.phase_table(schedule)
    params = cm.walk_parameters(CFG, WEIGHT, F_MIN, schedule.config.stride_height)
    out = np.empty(cm.OUT_SIZE)
    rng = np.random.default_rng(0)
    edges = [p.t_start for p in schedule.phases] + [p.t_end for p in schedule.phases]
    times = np.concatenate([np.linspace(-0.1, schedule.end_time + 0.5, 2001), edges])
    loads = [None] + [
        np.array([0.0, left, 0.0, 0.0, right, 0.0])
        for left, right in ((100, 0), (0, 100), (50, 50), (0, 0))
    ]
    swings = 0
    for t in times.tolist():
        index = schedule.phase(t).index
        for wrench in loads:
            for confirmed in (NO_CONFIRMED_STEP, index - 2, index - 1, index):
                touchdown = t - rng.uniform(0.0, 0.3)
                want = decide(
                    schedule, t, cm.on_ground(wrench, CFG), confirmed, touchdown, CFG, WEIGHT, F_MIN
                )
                measured = wrench is not None
                cm.walk_contact(
                    t,
                    wrench if measured else np.zeros(6),
                    measured,
                    confirmed,
                    touchdown,
                    table,
                    params,
                    out,
                )
                got = out.tolist()
                assert cm.STANCES[int(got[cm.OUT_STANCE])] == want.stance, (t, wrench, confirmed)
                swing = None if got[cm.OUT_SWING] < 0 else cm.LEGS[int(got[cm.OUT_SWING])]
                assert swing == want.swing and (got[cm.OUT_LATE] > 0) == want.late
                assert int(got[cm.OUT_CONFIRMED]) == want.confirmed_step
                assert got[cm.OUT_TOUCHDOWN] == want.touchdown_time
                caps = dict(zip(cm.LEGS, got[cm.OUT_CAPS : cm.OUT_CAPS + 2], strict=True))
                assert (caps if got[cm.OUT_CAPPED] else {}) == want.fz_max, (t, wrench, confirmed)
                if want.swing is not None:
                    swings += 1
                    target = np.concatenate(swing_target(schedule, t, want, CFG))
                    assert got[cm.OUT_TARGET :] == target.tolist(), (t, wrench, confirmed)
    assert swings > 1000  # the swing targets were compared, late ones among them
