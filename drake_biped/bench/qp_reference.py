"""The controllers' QP data at recorded closed-loop ticks: the reference of the lean tick.

`record` simulates a scenario and keeps, every `every`-th controller tick, what the tick reads
(time, robot state, the task's inputs, the task's memory by name) and the coefficients the task
hands `ParametricQp.update` (H, f, A, lb, ub, A_eq, b_eq). `replay` feeds the recorded inputs
and memory to a freshly built controller (of the code now) and returns the coefficients it
hands the solver, so tests/test_tick_reference.py compares the QP data of the lean tick with
the code before it (tests/data/qp_reference.npz, made by main's code at commit cb88e8e, before
the lean tick was merged) to 1e-12.

Only public pieces both versions have are used here (`QpController.memory`, the ports, the
update event), so the recording runs on the old tree:

    PYTHONPATH=<old tree> python drake_biped/bench/qp_reference.py tests/data/qp_reference.npz
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

# (scenario file stem, simulated seconds, every n-th tick): the stand, both ZMP walks (double
# and single support), the human-inspired walks (both stances), without and with CLF-K.
RECORDED = (
    ("stand", 0.5, 50),
    ("zmp_walking", 3.0, 60),
    ("unified_qp", 3.0, 60),
    ("human_walking", 1.5, 50),
    ("nominal_clf_k_qp", 1.5, 50),  # the human-inspired QP with the momentum CLF (eq. 59)
)
COEFFICIENTS = ("H", "f", "A", "lb", "ub", "A_eq", "b_eq")
TASK_INPUTS = ("foot_wrench", "com_reference", "plan")  # (plan: the ZMP task's planner)


def _spy_update(store: list):
    from drake_biped.control.qp import ParametricQp

    original = ParametricQp.update

    def update(self, H, f, A=None, lb=None, ub=None, A_eq=None, b_eq=None):
        n = self.num_vars
        store.append(
            {
                "H": np.array(H, dtype=float),
                "f": np.array(f, dtype=float),
                "A": np.zeros((0, n)) if A is None else np.array(A, dtype=float),
                "lb": np.zeros(0) if lb is None else np.array(lb, dtype=float),
                "ub": np.zeros(0) if ub is None else np.array(ub, dtype=float),
                "A_eq": np.zeros((0, n)) if A_eq is None else np.array(A_eq, dtype=float),
                "b_eq": np.zeros(0) if b_eq is None else np.array(b_eq, dtype=float),
            }
        )
        return original(self, H, f, A, lb, ub, A_eq, b_eq)

    return ParametricQp, original, update


def record(stem: str, duration: float, every: int) -> list[dict]:
    """Every `every`-th tick of the scenario's first `duration` s: inputs, memory, QP data."""
    import dataclasses

    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.run import simulate
    from drake_biped.scenario import load_scenario
    from drake_biped.systems.qp_controller import QpController

    scenario = load_scenario(DIAGRAMS / f"{stem}.yaml")
    scenario = dataclasses.replace(scenario, duration=duration)
    ticks, coefficients = [], []
    count = [0]
    original_tick = QpController.__dict__["_tick"]
    cls, original_update, spy = _spy_update(coefficients)

    def tick(controller, context, discrete_state):
        keep = count[0] % every == 0
        count[0] += 1
        if not keep:
            return original_tick(controller, context, discrete_state)
        row = {
            "t": context.get_time(),
            "robot_state": controller.get_robot_state_input_port().Eval(context).copy(),
            "memory": controller.memory(context),
        }
        for name in TASK_INPUTS:
            if controller.HasInputPort(name):
                port = controller.GetInputPort(name)
                if port.HasValue(context):
                    row[name] = port.Eval(context).copy()
        before = len(coefficients)
        cls.update = spy
        try:
            status = original_tick(controller, context, discrete_state)
        finally:
            cls.update = original_update
        if len(coefficients) == before + 1:  # a finite state: one QP
            row |= coefficients[-1]
            ticks.append(row)
        return status

    QpController._tick = tick
    try:
        simulate(scenario, progress=False)
    finally:
        QpController._tick = original_tick
    return ticks


def save(path: Path, recorded: dict[str, list[dict]]) -> None:
    arrays = {}
    for stem, ticks in recorded.items():
        arrays[f"{stem}/count"] = np.array(len(ticks))
        for i, row in enumerate(ticks):
            for key, value in row.items():
                if key == "memory":
                    arrays[f"{stem}/{i}/memory_names"] = np.array(list(value))
                    arrays[f"{stem}/{i}/memory_values"] = np.array(list(value.values()))
                else:
                    arrays[f"{stem}/{i}/{key}"] = np.asarray(value)
    np.savez_compressed(path, **arrays)


def load(path: Path) -> dict[str, list[dict]]:
    """stem -> the recorded ticks (each a dict as `record` makes it)."""
    out: dict[str, list[dict]] = {}
    with np.load(path) as data:
        stems = sorted({key.split("/")[0] for key in data.files})
        for stem in stems:
            ticks = []
            for i in range(int(data[f"{stem}/count"])):
                prefix = f"{stem}/{i}/"
                row = {}
                for key in data.files:
                    if key.startswith(prefix):
                        row[key[len(prefix) :]] = data[key]
                names = [str(n) for n in row.pop("memory_names")]
                row["memory"] = dict(zip(names, map(float, row.pop("memory_values")), strict=True))
                row["t"] = float(row["t"])
                ticks.append(row)
            out[stem] = ticks
    return out


def replay(controller, row: dict) -> dict:
    """The QP data `controller` hands its solver at the recorded tick `row` (its inputs and
    the task's memory set on a fresh context)."""
    context = controller.CreateDefaultContext()
    context.SetTime(row["t"])
    controller.get_robot_state_input_port().FixValue(context, row["robot_state"])
    for name in TASK_INPUTS:
        if name in row:
            controller.GetInputPort(name).FixValue(context, row[name])
    controller.set_memory(context, row["memory"])
    coefficients: list[dict] = []
    cls, original, spy = _spy_update(coefficients)
    cls.update = spy
    try:
        controller.EvalUniquePeriodicDiscreteUpdate(context)
    finally:
        cls.update = original
    if len(coefficients) != 1:
        raise RuntimeError(f"the tick at t = {row['t']} solved {len(coefficients)} QPs, not 1")
    return coefficients[0]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    path = Path(argv[0]) if argv else Path("tests/data/qp_reference.npz")
    recorded = {stem: record(stem, duration, every) for stem, duration, every in RECORDED}
    save(path, recorded)
    for stem, ticks in recorded.items():
        print(f"{stem}: {len(ticks)} ticks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
