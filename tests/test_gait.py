"""The gait schedule: phases, footsteps, ZMP bounds and reference, swing foot polynomials."""

import numpy as np
import pytest

from drake_biped.planning.gait import GaitConfig, GaitSchedule

L = 0.10  # step length [m]


@pytest.fixture(scope="module")
def schedule() -> GaitSchedule:
    return GaitSchedule(GaitConfig())  # 1 s DS, then 11 x (2 s SS + 1 s DS), right foot first


@pytest.mark.parametrize(
    "field, value",
    [
        ("t_ss", 0.0),
        ("t_ds", -1.0),
        ("initial_ds", float("nan")),
        ("num_steps", -1),
        ("num_steps", 2.5),
        ("first_swing", "up"),
        ("zmp_back", 0.2),
        ("zmp_goal_offset", 0.3),
        ("stride_height", -0.01),
    ],
)
def test_config_rejects_bad_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        GaitConfig(**{field: value})


def test_schedule_validates_and_copies_its_config():
    config = GaitConfig()
    config.t_ss = -1.0  # as yaml_load_typed would assign it, after __post_init__
    with pytest.raises(ValueError, match="t_ss"):
        GaitSchedule(config)
    config.t_ss = 2.0
    schedule = GaitSchedule(config)
    config.step_length = 1.0
    assert schedule.config.step_length == L


def test_config_loads_from_yaml():
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(schema=GaitConfig, data="num_steps: 4\nfirst_swing: left\n")
    assert (config.num_steps, config.first_swing, config.t_ss) == (4, "left", 2.0)


def test_phases_at_given_times(schedule):
    assert schedule.end_time == pytest.approx(1.0 + 11 * 3.0)
    p = schedule.phase(0.5)
    assert (p.kind, p.stance, p.swing, p.index) == ("double", ("left", "right"), None, 0)
    p = schedule.phase(1.0)  # a phase owns its start time
    assert (p.kind, p.stance, p.swing, p.index) == ("single", ("left",), "right", 1)
    assert (p.t_start, p.t_end) == (1.0, 3.0)
    assert schedule.phase(2.999).index == 1
    assert schedule.phase(3.0).kind == "double"
    p = schedule.phase(4.5)
    assert (p.kind, p.stance, p.swing) == ("single", ("right",), "left")
    assert schedule.phase(-1.0).index == 0
    last = schedule.phases[-1]
    assert schedule.phase(schedule.end_time + 100.0) is last  # standing forever
    assert last.kind == "double" and last.t_end == schedule.end_time
    assert len(schedule.phases) == 1 + 2 * 11


def test_footsteps_and_final_stance(schedule):
    steps = schedule.footsteps
    assert len(steps) == 11  # 10 forward steps and the closing step
    assert [s.foot for s in steps[:3]] == ["right", "left", "right"]
    assert steps[0].x - steps[0].liftoff_x == pytest.approx(L)  # from side by side: one length
    for prev, step in zip(steps[:-2], steps[1:-1], strict=True):
        assert step.x == pytest.approx(prev.x + L)  # one length ahead of the previous footstep
        assert step.x - step.liftoff_x == pytest.approx(2 * L)  # later swings move two lengths
    closing = steps[-1]
    assert closing.x == pytest.approx(steps[-2].x)  # brings the trailing foot beside
    assert schedule.final_feet["left"] == pytest.approx(schedule.final_feet["right"])
    assert schedule.final_midpoint == pytest.approx(10 * L)
    t_end = schedule.end_time + 5.0
    assert schedule.foot_x("left", t_end) == pytest.approx(schedule.foot_x("right", t_end))


def test_foot_x_on_the_ground_and_in_swing(schedule):
    assert schedule.foot_x("right", 0.5) == 0.0
    assert schedule.foot_x("left", 2.0) == 0.0  # stance
    assert schedule.foot_x("right", 1.0) == pytest.approx(0.0)  # lift-off
    assert schedule.foot_x("right", 2.0) == pytest.approx(L / 2)  # mid-swing
    assert schedule.foot_x("right", 3.5) == pytest.approx(L)  # landed
    assert schedule.landing_x(2.0) == pytest.approx(L)
    assert schedule.landing_x(3.5) is None


def test_swing_reference_boundary_conditions(schedule):
    h = schedule.config.stride_height
    for phase in (schedule.phases[1], schedule.phases[3], schedule.phases[-2]):
        p, v, a = schedule.swing_reference(phase.t_start)
        np.testing.assert_allclose(p, [phase.liftoff_x, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)
        np.testing.assert_allclose(a, 0.0, atol=1e-12)
        p, v, a = schedule.swing_reference(phase.t_end - 1e-9)  # touchdown, from inside the phase
        np.testing.assert_allclose(p, [phase.landing_x, 0.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(v, 0.0, atol=1e-8)
        np.testing.assert_allclose(a, 0.0, atol=1e-7)
        mid = 0.5 * (phase.t_start + phase.t_end)
        p, v, a = schedule.swing_reference(mid)
        assert p[1] == pytest.approx(h)  # stride height at mid-swing ...
        assert v[1] == pytest.approx(0.0, abs=1e-12)  # ... its maximum
        assert p[0] == pytest.approx(0.5 * (phase.liftoff_x + phase.landing_x))
    assert schedule.swing_reference(0.5) is None  # no swing foot in double support


def test_swing_reference_derivatives_are_consistent(schedule):
    eps = 1e-6
    for t in np.linspace(1.05, 2.95, 9):
        p0, v0, a0 = schedule.swing_reference(t - eps)
        p1, v1, a1 = schedule.swing_reference(t + eps)
        _, v, a = schedule.swing_reference(t)
        np.testing.assert_allclose((p1 - p0) / (2 * eps), v, atol=1e-7)
        np.testing.assert_allclose((v1 - v0) / (2 * eps), a, atol=1e-6)
    heights = [schedule.swing_reference(t)[0][1] for t in np.linspace(1.0, 3.0, 201)[:-1]]
    assert min(heights) >= -1e-15 and max(heights) == pytest.approx(0.05, abs=1e-9)


def test_zmp_bounds_and_reference(schedule):
    assert schedule.zmp_bounds(0.5) == pytest.approx((-0.05, 0.15))  # side by side
    assert schedule.zmp_bounds(2.0) == pytest.approx((-0.05, 0.15))  # left stance at 0
    assert schedule.zmp_bounds(3.5) == pytest.approx((-0.05, L + 0.15))  # rear to front foot
    assert schedule.zmp_bounds(5.0) == pytest.approx((L - 0.05, L + 0.15))  # right stance at L
    assert schedule.desired_zmp(0.0) == pytest.approx(0.0)  # the initial midpoint
    assert schedule.desired_zmp(2.0) == pytest.approx(0.05)  # stance ankle + offset
    assert schedule.desired_zmp(3.5) == pytest.approx(0.5 * (0.05 + L + 0.05))  # halfway
    assert schedule.desired_zmp(5.0) == pytest.approx(L + 0.05)
    assert schedule.desired_zmp(schedule.end_time + 3.0) == pytest.approx(schedule.final_midpoint)
    # The reference stays inside the support at all times.
    t = np.linspace(-1.0, schedule.end_time + 2.0, 5001)
    lo, hi = schedule.zmp_bounds(t)
    z = schedule.desired_zmp(t)
    assert np.all(lo <= z) and np.all(z <= hi)


def test_vectorized_queries_match_scalar_ones(schedule):
    t = np.concatenate([np.linspace(-1.0, schedule.end_time + 1.0, 777), [1.0, 3.0, 4.0]])
    lo, hi = schedule.zmp_bounds(t)
    z = schedule.desired_zmp(t)
    for i, ti in enumerate(t):
        assert (lo[i], hi[i]) == pytest.approx(schedule.zmp_bounds(float(ti)))
        assert z[i] == pytest.approx(schedule.desired_zmp(float(ti)))


def test_zmp_bounds_over_intersects_the_phases(schedule):
    # Across the touchdown at t = 3 (SS on the left, then DS): the single-support interval.
    assert schedule.zmp_bounds_over(2.95, 3.05) == pytest.approx((-0.05, 0.15))
    # Across the lift-off at t = 4 (DS, then SS on the right at L).
    assert schedule.zmp_bounds_over(3.95, 4.05) == pytest.approx((L - 0.05, L + 0.15))
    lo, hi = schedule.zmp_bounds_over(np.array([2.95, 3.95, 3.2]), np.array([3.05, 4.05, 3.8]))
    np.testing.assert_allclose(lo, [-0.05, L - 0.05, -0.05])
    np.testing.assert_allclose(hi, [0.15, L + 0.15, L + 0.15])


def test_left_first_and_offset_start():
    schedule = GaitSchedule(GaitConfig(num_steps=3, first_swing="left"), 0.5, 0.5)
    assert schedule.phase(1.5).swing == "left"
    assert schedule.footsteps[0].x == pytest.approx(0.6)
    assert schedule.final_midpoint == pytest.approx(0.5 + 3 * L)
