"""A stuck solve never stalls the loop: a QP that stops at its iteration or time limit is a
counted failure, and the controller (systems/qp_controller.py, where the hold is enforced)
holds the last good torques.

The limits are the solvers' own options (control/qp.py SOLVER_DEFAULTS, read when the QP is
built), set here low enough that the real solver stops early on real controller QPs.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control import qp
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
DURATION = 0.2  # [s]: 201 control ticks of the standing controller


def _stand_with(monkeypatch, solver: str, options: dict):
    monkeypatch.setitem(qp.SOLVER_DEFAULTS, solver, {**qp.SOLVER_DEFAULTS[solver], **options})
    scenario = load_scenario(ROOT / "diagrams" / "stand.yaml")
    controller = scenario.controller
    controller = dataclasses.replace(
        controller, qp=dataclasses.replace(controller.qp, solver=solver)
    )
    scenario = dataclasses.replace(scenario, duration=DURATION, controller=controller)
    return simulate(scenario, progress=False)


def _check_held_and_counted(log) -> np.ndarray:
    """The failed ticks; asserts each is counted once and holds the previous tick's torques."""
    ok = log.diagnostic("qp_ok")
    failed = np.flatnonzero(ok == 0.0)
    assert len(log.t) == round(DURATION / 0.001) + 1  # every tick ran: the loop did not stall
    np.testing.assert_array_equal(log.diagnostic("num_failures"), np.cumsum(ok == 0.0))
    for k in failed[failed > 0]:
        np.testing.assert_array_equal(log.u[k], log.u[k - 1])  # held, bit for bit
    return failed


def test_iteration_limit_on_some_ticks_is_counted_and_holds_torques(monkeypatch):
    # Clarabel needs more than 8 interior-point iterations on some of the standing QPs only.
    simulation = _stand_with(monkeypatch, "clarabel", {"max_iter": 8})
    log = simulation.log
    failed = _check_held_and_counted(log)
    assert 0 < len(failed) < len(log.t)  # a mix: the limit bites on some ticks
    np.testing.assert_array_equal(log.diagnostic("qp_iterations")[failed], 8)  # stopped at it
    solved = np.flatnonzero(log.diagnostic("qp_ok") == 1.0)
    assert any(not np.array_equal(log.u[k], log.u[k - 1]) for k in solved[solved > 0])
    assert not simulation.run["fell"]  # the held torques bridged the failed ticks


@pytest.mark.parametrize(
    "solver, options",
    [
        ("osqp", {"max_iter": 10}),
        ("osqp", {"time_limit": 1e-9}),
        ("clarabel", {"time_limit": 1e-9}),
    ],
)
def test_a_limit_hit_on_every_tick_is_counted_every_tick(monkeypatch, solver, options):
    log = _stand_with(monkeypatch, solver, options).log
    failed = _check_held_and_counted(log)
    assert len(failed) == len(log.t)
    np.testing.assert_array_equal(log.u, log.u[:1].repeat(len(log.t), axis=0))  # never changed
