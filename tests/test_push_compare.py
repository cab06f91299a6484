"""Table 2's measurements (analysis/push_compare.py) on synthetic signals with known RMS."""

import numpy as np
import pytest

from drake_biped.analysis import push_compare as pc

DT = 0.001


def synthetic(push_step=None, push_tau=0.21, push_ticks=50, error=None):
    """Three steps of 0.5 s (tau 0..0.499 s each, the step count rising at each touchdown),
    every desired value 1 and every actual value 1 + `error(steps, tau)`; a push of 700 N
    from the tick after tau reaches `push_tau` on `push_step`, for `push_ticks`."""
    n = 500
    steps = np.repeat(np.arange(3), n)
    tau = np.tile(np.arange(n) * DT, 3)
    t = np.arange(3 * n) * DT
    e = np.zeros(3 * n) if error is None else error(steps, tau)
    force = np.zeros(3 * n)
    if push_step is not None:
        first = int(np.flatnonzero((steps == push_step) & (tau >= push_tau))[0]) + 1
        force[first : first + push_ticks] = 700.0
    ones = {name: np.ones(3 * n) for name in pc.QUANTITIES}
    actual = {name: 1.0 + e for name in pc.QUANTITIES}
    return pc.PushSignals(t, steps, tau, force, actual, ones)


def test_the_window_runs_from_the_tick_after_the_phase_to_the_touchdown():
    s = synthetic()
    start, end = pc.window(s, step=1, tau=0.21, steps_after=0)
    assert (s.steps[start], s.tau[start]) == (1, pytest.approx(0.211))
    assert s.steps[end - 1] == 1 and s.steps[end] == 2
    whole, _ = pc.window(s, step=1, tau=0.21, steps_after=0, from_push=False)
    assert s.steps[whole] == 1 and s.steps[whole - 1] == 0
    _, end2 = pc.window(s, step=0, tau=0.21, steps_after=2)
    assert end2 == len(s.t)  # the log's end
    with pytest.raises(ValueError, match="never reaches"):
        pc.window(s, step=1, tau=0.6, steps_after=0)


def test_rms_of_the_error_and_of_the_value_over_the_window():
    # the error 0.3 on step 1 from tau 0.3 on, 0 elsewhere; the window [0.211, 0.5) of step 1
    s = synthetic(error=lambda steps, tau: np.where((steps == 1) & (tau >= 0.3), 0.3, 0.0))
    rms = pc.rms_table(s, step=1, tau=0.21, reading="error", win="push_to_touchdown")
    inside = 289  # ticks of the window: tau 0.211 .. 0.499
    expected = 0.3 * np.sqrt(200 / inside)  # 200 ticks at 0.3
    assert rms == pytest.approx(dict.fromkeys(pc.QUANTITIES, expected))
    value = pc.rms_table(s, step=1, tau=0.21, reading="value", win="push_to_touchdown")
    assert value["torso"] == pytest.approx(np.sqrt((200 * 1.3**2 + 89) / inside))
    # the whole step (500 ticks), and the pushed step with the one after (here the last)
    step = pc.rms_table(s, step=1, tau=0.21, reading="error", win="pushed_step")
    assert step["torso"] == pytest.approx(0.3 * np.sqrt(200 / 500))
    longer = pc.rms_table(s, step=1, tau=0.21, reading="error", win="steps_N_to_N+2")
    assert longer["torso"] == pytest.approx(0.3 * np.sqrt(200 / 1000))
    with pytest.raises(ValueError, match="reading, window"):
        pc.rms_table(s, 1, 0.21, "peak", "pushed_step")


def test_the_push_check_tells_the_triggered_push_from_a_wrong_one():
    good = pc.pushed_step_check(synthetic(push_step=1), step=1, tau=0.21, duration=0.05)
    assert good["as_triggered"] and good["steps"] == [1] and good["pushes"] == 1
    assert good["tau_at_start"] == pytest.approx(0.211) and good["ticks"] == 50
    wrong_step = pc.pushed_step_check(synthetic(push_step=2), step=1, tau=0.21, duration=0.05)
    assert not wrong_step["as_triggered"] and wrong_step["steps"] == [2]
    short = pc.pushed_step_check(synthetic(1, push_ticks=40), step=1, tau=0.21, duration=0.05)
    assert not short["as_triggered"]
    late = pc.pushed_step_check(synthetic(1, push_tau=0.3), step=1, tau=0.21, duration=0.05)
    assert not late["as_triggered"]
    assert pc.pushed_step_check(synthetic(), 1, 0.21, 0.05) == {"pushed": False}
    assert pc.steps_after_push(synthetic(), step=0) == 1
    chatter = synthetic()
    chatter.steps[1002:] += 2  # the touchdown detection firing again 2 ms later (two counts)
    assert pc.steps_after_push(chatter, step=0) == 1  # one step, not two


def test_the_table_sits_beside_the_chapters_and_the_claims_follow_the_numbers():
    results = {}
    for controller, scale in (("CLF-K-QP", 1.0), ("CLF-QP", 2.0)):
        for case in pc.CASES:
            rms = {"angular_momentum": 5.0 * scale, "hip_velocity": 0.2 * scale, "torso": 0.01}
            results[(controller, case, "error", "pushed_step")] = rms
    text = pc.markdown_table(results, "error", "pushed_step")
    assert "| push | 5 (12.919) | 0.2 (0.289) | 0.01 (0.008) |" in text
    assert "10 (24.965)" in text and "0.4 (0.075)" in text
    assert "n/a (3.496)" in pc.markdown_table(results, "value", "pushed_step")
    verdicts = {c["claim"].split()[2]: c["reproduced"] for c in pc.claims(results, *pc.CHOSEN)}
    # lower momentum and hip velocity: yes; a torso deviating more: no (equal RMS)
    assert verdicts == {"angular_momentum": True, "hip_velocity": True, "torso": False}
    rows = pc.table_rows(results)
    assert len(rows) == 4 and rows[0]["chapter_angular_momentum"] in (12.919, 3.496)
