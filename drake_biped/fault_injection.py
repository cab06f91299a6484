"""Faults and model errors of a scenario's `faults:` block (scenario.Faults), except the
measured-state ones, which systems/sensor_faults.py owns.

- `controller_robot`: the controller's RobotModel with the model error, a modified copy (its own
  plant's context parameters): the torso's mass scaled (with its rotational inertia, the shape
  kept) and every link's COM shifted in its body frame. The plant keeps the model file's.
- `InjectedSolveFailures`: the controller's hook that fails a share of the ticks' QP solves.
- `tick_random`: the one source of randomness of a run, a function of (seed, stream, tick), so
  a run does not depend on how often or in which order a port is evaluated.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.multibody.tree import BodyIndex, SpatialInertia

from drake_biped.control.robot_model import RobotModel

# Streams of tick_random: each fault draws its own numbers.
NOISE_STREAM, NAN_STREAM, SOLVE_STREAM = 0, 1, 2
INJECTED_FAILURE = "kInjectedFailure"  # the QpResult status of an injected failure


def tick_random(seed: int, stream: int, tick: int) -> np.random.Generator:
    """A generator seeded by (seed, stream, tick) alone."""
    return np.random.default_rng((seed, stream, tick))


def tick_index(t: float, period: float) -> int:
    """The control tick at time `t` (ticks are on the grid k * period)."""
    return round(t / period)


def has_model_error(faults) -> bool:
    return (faults.torso_mass_error, faults.com_offset_x, faults.com_offset_z) != (0.0, 0.0, 0.0)


def apply_model_error(robot: RobotModel, faults) -> None:
    """Changes `robot`'s own context: the torso's mass x (1 + torso_mass_error) (its central
    rotational inertia scaled alike), every body's COM + (com_offset_x, 0, com_offset_z) in its
    body frame (central inertia kept)."""
    plant, context = robot.plant, robot.context
    offset = np.array([faults.com_offset_x, 0.0, faults.com_offset_z])
    for i in range(1, plant.num_bodies()):  # every body but the world
        body = plant.get_body(BodyIndex(i))
        M = body.CalcSpatialInertiaInBodyFrame(context)
        mass, com = M.get_mass(), M.get_com()
        if mass == 0.0:
            continue
        central = M.Shift(com).CalcRotationalInertia()
        if body.name() == "torso":
            scale = 1.0 + faults.torso_mass_error
            mass, central = mass * scale, central * scale
        body.SetSpatialInertiaInBodyFrame(
            context, SpatialInertia.MakeFromCentralInertia(mass, com + offset, central)
        )
    robot.parameters_changed()  # its total mass and compiled kernel read the new ones


def controller_robot(model: str, faults) -> RobotModel | None:
    """The controller's model with the scenario's model error; None when there is none (the
    controller then parses its own)."""
    if not has_model_error(faults):
        return None
    robot = RobotModel(model)
    apply_model_error(robot, faults)
    return robot


def failed_solution(solution):
    """`solution` as a failed solve: its QpResult not ok (status INJECTED_FAILURE), and its
    own `ok` field False where it has one (else `ok` follows the result)."""
    result = dataclasses.replace(solution.result, ok=False, status=INJECTED_FAILURE)
    changes = {"result": result}
    if "ok" in {f.name for f in dataclasses.fields(solution)}:
        changes["ok"] = False
    failed = dataclasses.replace(solution, **changes)
    assert not failed.ok
    return failed


class InjectedSolveFailures:
    """The QpController's `solve_fault` hook: on a share `rate` of the ticks (drawn per tick
    from `seed`) the tick's solution is replaced by a failed one, which the controller then
    handles as any failed solve (torques held, counted in num_failures).

    Args:
        seed: faults.seed.
        rate: faults.qp_failure_rate, in [0, 1].
        period: the control tick [s].
    """

    def __init__(self, seed: int, rate: float, period: float):
        self.seed, self.rate, self.period = seed, rate, period

    def fails(self, t: float) -> bool:
        k = tick_index(t, self.period)
        return bool(tick_random(self.seed, SOLVE_STREAM, k).random() < self.rate)

    def __call__(self, t: float, solution):
        return failed_solution(solution) if self.fails(t) else solution


def solve_faults(faults, period: float) -> InjectedSolveFailures | None:
    """The controller's solve_fault hook of the scenario's faults, None when none."""
    if faults.qp_failure_rate == 0.0:
        return None
    return InjectedSolveFailures(faults.seed, faults.qp_failure_rate, period)
