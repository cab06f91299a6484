"""run.RunMonitor and its PushRules on scripted runs: the monitor is called tick by tick on a
stand-in of the diagram whose hip height, pitch, contacts off the soles, push start and task
step count follow a script, so every rule (touchdowns min_step_time apart after the push, the
end settle_time after the last one, the stall limit, the torso from the push on, the unpushed
end, a checkpoint's walk to its step and last rise) is checked at the tick it must fire.

The ticks are 2^-10 s apart and the times below multiples of it: every difference is exact, a
rule's boundary (t - last == min_step_time) is hit exactly."""

import math
import types
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_biped.analysis.sweep import MAX_STEP_TIME, SweepRunner
from drake_biped.run import PushRules, RunMonitor
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import WALKING_STATE
from drake_biped.tasks.registry import task_entry

DIAGRAMS = Path(__file__).resolve().parent.parent / "diagrams"
TICK = 2.0**-10  # [s]
NAMES = ["base_qx", "base_z", "base_qz", "left_hip_q"]  # the monitor reads base_z and base_qz
HIP, UPRIGHT = 0.8, 0.0
REACHED = EventStatus.Severity.kReachedTermination


def _phase_push(at: float):
    """The start time a phase-triggered push injector reports: NaN until it triggers at `at`
    (a time trigger reports its time from the start: see the torso test)."""
    return lambda t: at if t >= at else math.nan


@pytest.fixture(scope="module")
def human_scenario():
    return load_scenario(DIAGRAMS / "nominal_clf_qp.yaml")


class _Script:
    """What the stand-in diagram reads at time t: hip height, pitch, other contacts, the push's
    start (NaN: not started), the task's step count (rising at `rises`)."""

    def __init__(self, rises=(), start=math.nan, pitch=UPRIGHT, hip=HIP, others=0.0, count0=0):
        self.rises, self.start, self.pitch, self.hip = sorted(rises), start, pitch, hip
        self.others, self.count0, self.t = others, count0, 0.0

    def get_time(self):
        return self.t

    def value(self, x):
        return x(self.t) if callable(x) else x

    def count(self):
        return self.count0 + sum(1 for r in self.rises if r <= self.t)

    def get_discrete_state_vector(self):
        """The controller's one state group: the step count at its entry, NaN elsewhere."""
        return _CountAt(self)


# The stand-in controller's walking_state block: not at the group's start, so an entry read
# from the index alone, or from another block, reads NaN (and int(round(NaN)) raises).
BLOCK = slice(5, 5 + len(WALKING_STATE))
COUNT_ENTRY = BLOCK.start + WALKING_STATE.index("steps")


class _CountAt:
    def __init__(self, script):
        self._script = script

    def __getitem__(self, index):
        return self._script.count() if index == COUNT_ENTRY else math.nan


class _Port:
    def __init__(self, read):
        self.read = read

    def Eval(self, script):
        return self.read(script)


class _Part:
    """A subsystem of the stand-in: its context is the script itself."""

    def __init__(self, **methods):
        self.__dict__.update(methods)

    def GetMyContextFromRoot(self, root):
        return root


class _Diagram(LeafSystem):
    """A System (EventStatus.ReachedTermination needs one) holding the sensor and injector."""

    def __init__(self, parts):
        super().__init__()
        self._parts = parts

    def GetSubsystemByName(self, name):
        return self._parts[name]


def _built(scenario):
    sensor = _Part(GetOutputPort=lambda name: _Port(lambda s: np.array([s.value(s.others)])))
    injector = _Part(start_time=lambda s: s.value(s.start))
    plant = _Part(
        GetJointByName=lambda name: types.SimpleNamespace(position_start=lambda: 0),
        GetPositionNames=lambda add_model_instance_prefix: NAMES,
        num_discrete_state_groups=lambda: (
            0
        ),  # (GetPositions: a real plant's, tests/test_run_fall.py)
        GetPositions=lambda s: np.array([0.0, s.value(s.hip), s.value(s.pitch), 0.1]),
    )
    controller = _Part(block=lambda name: {"walking_state": BLOCK}[name])  # (state: _Script's)
    diagram = _Diagram({"foot_wrench_sensor": sensor, "push_injector": injector})
    return types.SimpleNamespace(
        plant=plant, diagram=diagram, controller=controller, scenario=scenario
    )


def _run(monitor, script, until=6.0):
    """Calls the monitor every tick from t = 0; (t, message) where it stopped, else None."""
    for k in range(int(until / TICK) + 1):
        script.t = k * TICK
        status = monitor(script)
        if status.severity() == REACHED:
            return script.t, status.message()
    return None


def _rules(**changed):
    rules = dict(step=1, touchdowns=100, min_step_time=0.25, stall_time=math.inf)
    rules.update(changed)
    return PushRules(**rules)


def test_a_touchdown_counts_after_the_push_at_least_min_step_time_after_the_last_rise(
    human_scenario,
):
    monitor = RunMonitor(_built(human_scenario), push=_rules())
    # 0.25: before the push (0.375). 0.5: counted. 0.625: a double detection (0.125 after).
    # 0.8125: 0.1875 after the double detection (0.3125 after the counted one): not counted.
    # 1.0625: exactly min_step_time after the last rise: counted.
    script = _Script(rises=(0.25, 0.5, 0.625, 0.8125, 1.0625), start=_phase_push(0.375))
    assert _run(monitor, script, until=1.5) is None
    assert monitor.touchdowns == 2 and monitor.fall is None and not monitor.done


def test_the_run_ends_settle_time_after_touchdown_n(human_scenario):
    period = human_scenario.controller.period
    rules = _rules(touchdowns=2, settle_time=0.5)
    monitor = RunMonitor(_built(human_scenario), push=rules)
    stopped = _run(monitor, _Script(rises=(0.5, 1.0, 1.75), start=_phase_push(0.25)))
    assert stopped is not None and stopped[1] == "the run's end"
    assert 1.5 - 0.5 * period <= stopped[0] < 1.5 - 0.5 * period + TICK  # 0.5 s after 1.0
    assert monitor.done and monitor.fall is None and monitor.touchdowns == 2


def test_a_walk_that_does_not_step_on_after_the_push_has_stalled(human_scenario):
    monitor = RunMonitor(_built(human_scenario), push=_rules(touchdowns=2, stall_time=1.0))
    stopped = _run(monitor, _Script(rises=(0.75,), start=_phase_push(0.5)))
    assert stopped is not None and stopped[0] == 1.5 + TICK  # the first tick beyond 0.5 + 1.0
    assert monitor.fall == {"time": 1.5 + TICK, "reason": "not 2 steps within 1.0 s"}
    assert not monitor.done and monitor.touchdowns == 1


def test_the_torso_rule_holds_from_the_push_on(human_scenario):
    rules = _rules(fall_torso_angle=0.5)
    monitor = RunMonitor(_built(human_scenario), push=rules)
    assert _run(monitor, _Script(start=0.25, pitch=-0.6))[0] == 0.25  # not before the push
    assert monitor.fall == {"time": 0.25, "reason": "torso pitch beyond 0.5 rad"}
    # A pitch within the angle is no fall (the hip, 0.8 m high, is beyond it: not read).
    quiet = RunMonitor(_built(human_scenario), push=_rules(fall_torso_angle=0.7))
    assert _run(quiet, _Script(start=0.25, pitch=0.6), until=1.0) is None and quiet.fall is None


def test_a_time_triggered_push_counts_only_the_touchdowns_after_it(human_scenario):
    # A time trigger reports its start from t = 0 (not NaN before it): the rises at 0.5 and
    # 0.75 come before the push at 1.0 and do not count; the one at 1.5 does.
    monitor = RunMonitor(_built(human_scenario), push=_rules(step=5))
    assert _run(monitor, _Script(rises=(0.5, 0.75, 1.5), start=1.0), until=2.0) is None
    assert monitor.touchdowns == 1 and not monitor.unpushed


def test_a_pushed_step_passed_without_the_push_ends_unpushed(human_scenario):
    monitor = RunMonitor(_built(human_scenario), push=_rules(step=2))
    stopped = _run(monitor, _Script(rises=(0.5, 1.0, 1.5)))  # no push: rho never reached
    assert stopped == (1.5, "the pushed step ended without the push")
    assert monitor.unpushed and monitor.fall is None and monitor.touchdowns == 0


def test_a_checkpoints_walk_ends_where_the_count_reaches_the_step(human_scenario):
    monitor = RunMonitor(_built(human_scenario), push=_rules(step=2, until_step=True))
    script = _Script(rises=(0.5, 1.0, 1.5), pitch=1.0)  # nothing else checked: not the torso
    assert _run(monitor, script) == (1.0, "the checkpoint's step")
    assert monitor.reached and monitor.fall is None


def test_a_run_from_a_checkpoint_remembers_the_last_rise(human_scenario):
    # The checkpoint was taken at 0.375, the count having risen to 3 at 0.3125: a rise at 0.5
    # is a double detection of that touchdown, the one at 0.75 the pushed step's end.
    monitor = RunMonitor(_built(human_scenario), push=_rules(step=3, last_rise=0.3125))
    script = _Script(rises=(0.5, 0.75), start=_phase_push(0.4375), count0=3)
    for k in range(int(0.375 / TICK), int(1.0 / TICK)):
        script.t = k * TICK
        assert monitor(script).severity() != REACHED
    assert monitor.touchdowns == 1


@pytest.mark.parametrize(
    "script, reason",
    [
        (_Script(hip=lambda t: 0.3 if t >= 0.5 else HIP), "hip height 0.300 m below"),
        (_Script(others=lambda t: 1.0 if t >= 0.5 else 0.0), "1 contact(s) on bodies other"),
    ],
)
def test_a_fall_stops_the_run_with_or_without_push_rules(human_scenario, script, reason):
    for push in (None, _rules()):
        script.t = 0.0
        monitor = RunMonitor(_built(human_scenario), push=push)
        stopped = _run(monitor, script, until=1.0)
        assert stopped is not None and stopped[0] == 0.5 and reason in stopped[1]
        assert monitor.fall["time"] == 0.5 and reason in monitor.fall["reason"]


def test_a_walk_without_a_step_count_ends_at_a_fall_or_its_end():
    scenario = load_scenario(DIAGRAMS / "zmp_walking.yaml")
    assert task_entry(scenario.task).step_output is None
    monitor = RunMonitor(_built(scenario), push=_rules(fall_torso_angle=0.5, stall_time=0.5))
    assert _run(monitor, _Script(start=0.25), until=2.0) is None  # no count: no stall
    tipped = RunMonitor(_built(scenario), push=_rules(fall_torso_angle=0.5))
    assert _run(tipped, _Script(start=0.25, pitch=lambda t: t))[0] == 0.5 + TICK


def test_a_sweeps_run_ends_after_the_pushed_step_and_steps_after_push_more(human_scenario):
    """SweepRunner._monitor's rules: touchdown 1 ends the pushed step, the run ends
    settle_time after touchdown 1 + steps_after_push; MAX_STEP_TIME per touchdown to stall."""
    runner = types.SimpleNamespace(
        built=_built(human_scenario),
        steps_after_push=2,
        settle_time=0.25,
        fall_torso_angle=0.5,
        simulator=types.SimpleNamespace(set_monitor=lambda monitor: None),
    )
    period = human_scenario.controller.period
    monitor = SweepRunner._monitor(runner, 10.0, 1)
    stopped = _run(monitor, _Script(rises=(0.5, 1.0, 1.5, 2.0), start=_phase_push(0.25)))
    assert stopped is not None and stopped[1] == "the run's end" and monitor.touchdowns == 3
    assert 1.75 - 0.5 * period <= stopped[0] < 1.75 - 0.5 * period + TICK
    stalled = SweepRunner._monitor(runner, 10.0, 1)
    stopped = _run(stalled, _Script(rises=(0.5, 1.0), start=_phase_push(0.25)), until=10.0)
    assert stopped[0] == 0.25 + 3 * MAX_STEP_TIME + TICK and "not 3 steps" in stopped[1]
