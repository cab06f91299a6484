"""bench/tick.py's helpers of the A/B studies (diagrams/studies/human_tick_ab.py,
zmp_tick_ab.py): the patches set and put back, the profiler around a patched tick, the figures
and their table; zmp_tick_ab's two versions dispatched alike; no timing assertions."""

import types

import pytest
from script_modules import load_script

from drake_biped.bench import tick
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario
from drake_biped.systems.qp_controller import QpController


def test_patched_sets_its_values_and_puts_the_old_ones_back_after_an_error():
    module = types.SimpleNamespace(a=1, b=2)

    class Owner:
        x = "x"

    with pytest.raises(RuntimeError), tick.patched((module, "a", 10), (Owner, "x", "y")):
        assert (module.a, module.b, Owner.x) == (10, 2, "y")
        raise RuntimeError
    assert (module.a, module.b, Owner.x) == (1, 2, "x")


def test_profiled_runs_a_patched_tick_inside_the_profilers_tick():
    scenario = tick.with_solver(load_scenario(DIAGRAMS / "stand.yaml"), "daqp")
    original, inside = QpController.__dict__["_tick"], []

    def patched_tick(controller, context, discrete_state):
        inside.append(profiler._current is not None)  # a tick of the profiler's open
        return original(controller, context, discrete_state)

    with tick.profiled((QpController, "_tick", patched_tick)) as profiler:
        c, ctx = tick.fixed_input_context(build_diagram(scenario), 0.5)
        for _ in range(5):
            ctx.SetTime(0.5)  # invalidates the cached update: every Eval ticks
            c.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert inside == [True] * 5 and len(profiler.ticks) == 5
    assert all(t["solve"] > 0 for t in profiler.ticks)
    assert QpController.__dict__["_tick"] is original


def test_tick_stats_gives_each_pieces_median_and_10th_percentile_and_the_rest():
    # tick k: each piece k us, the tick 10 k us (k = 1..10, 20; not the mean): bookkeeping 6 k us
    ks = [*range(1, 11), 20]
    ticks = [dict.fromkeys(tick.PIECES, k * 1e-6) | {"tick": 10 * k * 1e-6} for k in ks]
    stats = tick.tick_stats(ticks)
    assert list(stats) == list(tick.TICK_COLUMNS)
    assert stats["tick"] == pytest.approx({"median": 60.0, "p10": 20.0})
    assert stats["bookkeeping"] == pytest.approx({"median": 36.0, "p10": 12.0})
    for piece in tick.PIECES:
        assert stats[piece] == pytest.approx({"median": 6.0, "p10": 2.0})


def test_the_ab_table_gives_the_median_over_rounds_old_against_new():
    def stats(median, p10):
        return {name: {"median": median, "p10": p10} for name in tick.TICK_COLUMNS}

    rounds = {"stand": {"old": [stats(1, 0), stats(3, 2), stats(11, 10)], "new": [stats(7, 6)]}}
    lines = tick.ab_markdown(rounds).splitlines()
    assert lines[0] == "| scenario | statistic | " + " | ".join(tick.TICK_COLUMNS) + " |"
    cells = len(tick.TICK_COLUMNS)
    assert lines[2:] == [
        "| stand | median | " + " | ".join(["3 / 7"] * cells) + " |",
        "| stand | p10 | " + " | ".join(["2 / 6"] * cells) + " |",
    ]


def _zmp_tick_ab():
    """diagrams/studies/zmp_tick_ab.py as a module (it imports no copy until main runs)."""
    return load_script("diagrams/studies/zmp_tick_ab.py")


def _stub_version(calls: list, reuse_flag: bool = True) -> dict:
    """A version's modules as zmp_tick_ab.load_version gives them, each piece logging
    (its class, its arguments) to `calls` (no copy loaded: nothing compiled)."""

    class RobotModel:
        def __init__(self, model_file):
            self.model_file = model_file

        if reuse_flag:

            def evaluate(self, state, reuse=False):
                calls.append(("evaluate", self.model_file, state, reuse))
                return "snap"

        else:

            def evaluate(self, state):
                calls.append(("evaluate", self.model_file, state, "no flag"))
                return "snap"

    def piece(name):
        def method(self, *args):
            calls.append((name, *args))

        return type(name, (), {"assemble": method, "solve": method, "write": method})

    class ScheduledContact:
        def __init__(self, schedule, switching, robot, config):
            calls.append(("contact", schedule, switching, robot, config))

    clf = types.SimpleNamespace(
        ClfQp=piece("ClfQp"), _KktWorkspace=piece("_KktWorkspace"), OutputClf=piece("OutputClf")
    )
    return {
        "robot_model": types.SimpleNamespace(RobotModel=RobotModel),
        "clf_qp": clf,
        "zmp_tracking": types.SimpleNamespace(ScheduledContact=ScheduledContact),
    }


def _one_tick(versions, old: bool, controller, robot):
    """The dispatched pieces of a tick as the controller's code calls them."""
    from drake_biped.control import clf_qp, robot_model

    versions.use(old, controller)
    robot_model.RobotModel.evaluate(robot, "x", reuse=True)
    clf_qp.ClfQp.assemble(None, "snap", "problem")
    clf_qp._KktWorkspace.solve(None, "snap", ("left",), 0.1)
    clf_qp.OutputClf.write(None, "dyn", "problem", 1, 2, 3, 4)


def test_zmp_tick_ab_both_sides_take_the_same_path_in_an_a_a_run():
    # Two copies of one version: each side its own twin and contact, evaluate with the
    # controller's reuse, the same calls in the same order (the old side once took a twin
    # without reuse, the new one the controller's own model).
    study = _zmp_tick_ab()
    old_calls, new_calls = [], []
    versions = study.Versions(
        study.Version(_stub_version(old_calls)), study.Version(_stub_version(new_calls))
    )
    contact = types.SimpleNamespace(schedule="schedule", switching="switching")
    task = types.SimpleNamespace(contact=contact)
    controller = types.SimpleNamespace(task=task, robot="robot", config="config")
    versions.start("model.urdf")
    with tick.patched(*versions.patches()):
        for k in range(4):
            _one_tick(versions, k % 2 == 0, controller, "robot")
            assert task.contact is not contact  # the side's twin
    assert old_calls == new_calls
    assert old_calls[0] == ("contact", "schedule", "switching", "robot", "config")
    assert ("evaluate", "model.urdf", "x", True) in old_calls
    assert [c[0] for c in old_calls[1:5]] == ["evaluate", "ClfQp", "_KktWorkspace", "OutputClf"]


def test_zmp_tick_ab_calls_a_version_without_reuse_as_its_controller_did():
    study = _zmp_tick_ab()
    calls = []
    version = study.Version(_stub_version(calls, reuse_flag=False))
    version.start("model.urdf")
    version.evaluate("robot", "x", reuse=True)
    assert calls == [("evaluate", "model.urdf", "x", "no flag")]


def test_a_round_is_appended_per_version_and_printed(capsys):
    from collections import defaultdict

    from drake_biped.bench.tick import add_round

    rounds = defaultdict(lambda: {"old": [], "new": []})
    row = {"old": {"tick": {"median": 150.4}}, "new": {"tick": {"median": 120.6}}}
    add_round(rounds, 3, "stand", row)
    assert rounds["stand"]["old"] == [row["old"]] and rounds["stand"]["new"] == [row["new"]]
    assert capsys.readouterr().out == "round 3 stand: tick median old 150 new 121 us\n"
