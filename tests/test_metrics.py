"""The run metrics on hand-made logs: measured ZMP, support polygon, slip, steps."""

from types import SimpleNamespace

import numpy as np
import pytest

from drake_biped.analysis.metrics import (
    SupportGeometry,
    measured_zmp,
    stance_slip,
    steps_completed,
    support_polygon,
)
from drake_biped.planning.gait import GaitConfig, GaitSchedule

GEOMETRY = SupportGeometry(heel=0.05, toe=0.15)


def test_measured_zmp_is_eq_21_summed_over_the_feet():
    # Left sole at 0.0 carries 100 N with My = -5 N m (its ZMP 5 cm ahead); right at 0.2 m,
    # 300 N, My = +3 N m (1 cm behind).
    wrench = np.array([[[0.0, 100.0, -5.0], [0.0, 300.0, 3.0]]])
    soles = np.array([[[0.0, 0.0, 0.0], [0.2, 0.0, 0.0]]])
    zmp, in_contact = measured_zmp(SimpleNamespace(foot_wrench=wrench), soles)
    assert zmp[0] == pytest.approx((100 * 0.05 + 300 * 0.19) / 400)
    assert in_contact.tolist() == [[True, True]]
    lo, hi = support_polygon(soles, in_contact, GEOMETRY)
    assert (lo[0], hi[0]) == pytest.approx((-0.05, 0.35))
    lo, hi = support_polygon(soles, np.array([[False, True]]), GEOMETRY)
    assert (lo[0], hi[0]) == pytest.approx((0.15, 0.35))


def test_stance_slip_measures_a_sliding_sole():
    n = 50
    soles = np.zeros((n, 2, 3))
    soles[:, 0, 0] = np.linspace(0.0, 0.004, n)  # the left sole slides 4 mm while loaded
    soles[:, 1, 2] = 0.01  # the right sole pitched 0.01 rad, but in the air
    in_contact = np.zeros((n, 2), bool)
    in_contact[:, 0] = True
    slip, pitch = stance_slip(soles, in_contact)
    assert slip == pytest.approx(0.004)
    assert pitch == 0.0


def test_a_step_counts_only_where_it_was_planned():
    schedule = GaitSchedule(GaitConfig(num_steps=1), 0.0, 0.0)
    t = np.arange(0.0, schedule.end_time, 0.01)
    in_contact = np.ones((len(t), 2), bool)
    first = schedule.footsteps[0]
    i = ["left", "right"].index(first.foot)
    soles = np.zeros((len(t), 2, 3))
    soles[t >= first.t_touchdown, i, 0] = first.x  # lands on target
    log = SimpleNamespace(t=t)
    assert steps_completed(log, soles, in_contact, schedule) >= 1
    soles[t >= first.t_touchdown, i, 0] = first.x + 0.05  # lands 5 cm long
    assert steps_completed(log, soles, in_contact, schedule) == 0


def test_no_zmp_without_ground_contact():
    """In the air (both feet below the contact threshold) the ZMP is undefined: NaN."""
    wrench = np.array([[[0.0, 3.0, 0.1], [0.0, 2.0, 0.0]]])
    soles = np.zeros((1, 2, 3))
    zmp, in_contact = measured_zmp(SimpleNamespace(foot_wrench=wrench), soles)
    assert np.isnan(zmp[0]) and not in_contact.any()
