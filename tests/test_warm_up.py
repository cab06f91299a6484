"""numba's kernels compile (or load from their cache) when a controller is built, not in the
simulation's first tick (compiled.warm_up): a built controller's first ticks make numba neither
compile nor load anything, for every controller and backend; warm_up says on stderr which kernel
it compiles, and nothing for a kernel it has."""

import json
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

from drake_biped.control import compiled

REPO = Path(__file__).resolve().parents[1]


def _toy(a, s):  # uncached below: it compiles in every process, so the message is certain
    for i in range(a.shape[0]):
        a[i] *= s


def test_warm_up_compiles_a_registered_kernel_once_and_says_so(capsys):
    compiled.warm_up()  # the package's own kernels first (an edit of compiled.py recompiles)
    capsys.readouterr()
    toy = numba.njit(_toy)
    compiled.register(toy, (compiled.array(1), numba.float64), (np.zeros(2, np.int64), 2))
    assert toy.signatures == []
    assert compiled.warm_up() == ["_toy"]
    err = capsys.readouterr().err
    assert "compiling _toy" in err and "compiled 1 kernels" in err
    assert sorted(str(s) for s in toy.signatures) == [
        "(Array(float64, 1, 'C', False, aligned=True), float64)",
        "(Array(int64, 1, 'C', False, aligned=True), int64)",
    ]
    assert compiled.warm_up() == []  # nothing left to do: nothing printed
    assert capsys.readouterr().err == ""
    a = np.ones(3)
    toy(a, 3.0)  # the call site's types: the warmed-up overload, no new one
    assert len(toy.overloads) == 2 and a.tolist() == [3.0, 3.0, 3.0]
    compiled._REGISTRY[:] = [e for e in compiled._REGISTRY if e[0] is not toy]


_FIRST_TICKS = """
import dataclasses, gc, json
import numba
from numba.core import event
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from drake_biped.bench.controllers import DIAGRAMS
from drake_biped.diagram import build_diagram
from drake_biped.scenario import load_scenario

def overloads():
    return {
        f"{d.py_func.__module__}.{d.py_func.__qualname__}": len(d.overloads)
        for d in gc.get_objects() if isinstance(d, numba.core.dispatcher.Dispatcher)
    }

report = {}
for stem, solver in %s:
    scenario = load_scenario(DIAGRAMS / f"{stem}.yaml")
    qp = dataclasses.replace(scenario.controller.qp, solver=solver)
    scenario = dataclasses.replace(
        scenario, duration=0.02, controller=dataclasses.replace(scenario.controller, qp=qp)
    )
    built = build_diagram(scenario)  # the controller warms the kernels up here
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    built.set_initial_state(simulator.get_mutable_context())
    before, recorder = overloads(), event.RecordingListener()
    with event.install_listener("numba:compile", recorder):
        simulator.AdvanceTo(scenario.duration)  # the initialization tick and 20 more
    after = overloads()
    report[f"{stem} {solver}"] = {
        "compiled": sorted({e.data["dispatcher"].py_func.__qualname__ for _, e in recorder.buffer}),
        "new overloads": sorted(k for k in after if after[k] != before.get(k, 0)),
        "kernels": sum(1 for k in after if after[k]),
    }
print(json.dumps(report))
"""

CONTROLLERS = [
    ("stand", "daqp"),
    ("zmp_walking", "daqp"),
    ("zmp_walking", "clarabel"),
    ("unified_qp", "daqp"),
    ("nominal_clf_qp", "daqp"),
    ("nominal_clf_k_qp", "daqp"),
]


def test_a_built_controller_s_first_ticks_compile_and_load_nothing():
    # A fresh interpreter: in this one other tests may have run the kernels already.
    code = _FIRST_TICKS % (CONTROLLERS,)
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert set(report) == {f"{s} {b}" for s, b in CONTROLLERS}
    for name, seen in report.items():
        assert seen["compiled"] == [] and seen["new overloads"] == [], (name, seen)
        assert seen["kernels"] >= 3, (name, seen)  # the tick's kernels were there, loaded
