"""Live telemetry in the Meshcat scene: the COM and its ground projection, the measured ZMP
and the support polygon (the formulas of analysis/metrics.py, on the current sample), the push
as an arrow while it acts, and a status line (time, step, real-time rate, QP failures, a fall).

Meshcat has no text object: the status line is the label of a control-panel button, replaced
when it changes (clicking it does nothing). Replacing a control redraws the panel, which can
swallow a click in progress, so the line holds only what changes slowly: the time in whole
seconds, the step, the rate of the last measurement window, the failures, a pause or a fall.
"""

from __future__ import annotations

import types

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform

from drake_biped.analysis.metrics import measured_zmp, support_polygon
from drake_biped.analysis.records import sole_trajectories
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.diagram import BuiltDiagram
from drake_biped.model_params import LEGS
from drake_biped.systems.foot_wrench_sensor import WRENCH_FIELDS
from drake_biped.tasks.registry import contact_threshold

ROOT = "/live"
ARROW_PER_NEWTON = 0.5 / 700.0  # [m/N]: the chapter's 700 N push is drawn 0.5 m long
GROUND = 0.002  # [m] above the ground, so the markers show over it
BLUE, GREY, RED, ORANGE = (
    Rgba(0.1, 0.3, 0.9, 1),
    Rgba(0.4, 0.4, 0.4, 1),
    Rgba(0.9, 0.1, 0.1, 1),
    Rgba(1, 0.5, 0, 1),
)


def scheduled_steps(built: BuiltDiagram, t: float) -> tuple[int, int]:
    """(steps whose scheduled touchdown has passed, steps of the walk); (0, 0) standing."""
    if built.schedule is None:
        return 0, 0
    steps = built.schedule.footsteps
    return sum(step.t_touchdown <= t for step in steps), len(steps)


class Telemetry:
    """Draws one built diagram's state into Meshcat (`update`, a few times a second)."""

    def __init__(self, meshcat: Meshcat, built: BuiltDiagram):
        self.meshcat, self.built = meshcat, built
        self._status: str | None = None
        self._fell_drawn = False
        self._threshold = contact_threshold(built.scenario)
        self._failures = DIAGNOSTICS.index("num_failures")
        self._injector = built.diagram.GetSubsystemByName("push_injector")
        self._torso = built.plant.GetBodyByName("torso")
        self._height = built.scenario.push.height
        meshcat.Delete(ROOT)
        meshcat.SetObject(f"{ROOT}/com", Sphere(0.03), BLUE)
        meshcat.SetObject(f"{ROOT}/com_ground", Cylinder(0.025, 0.002), BLUE)
        meshcat.SetObject(f"{ROOT}/zmp", Sphere(0.012), RED)

    def _port(self, system: str, port: str, context) -> np.ndarray:
        sub = self.built.diagram.GetSubsystemByName(system)
        return sub.GetOutputPort(port).Eval(sub.GetMyContextFromRoot(context))

    def update(self, context, rate: float, fall: dict | None, paused: bool, note: str = "") -> None:
        plant = self.built.plant
        plant_context = plant.GetMyContextFromRoot(context)
        # The true COM (the COM sensor's is the controller's: its model, the measured state).
        p_com = plant.CalcCenterOfMassPositionInWorld(plant_context)
        com = (p_com[0], p_com[2])
        m = self.meshcat
        m.SetTransform(f"{ROOT}/com", RigidTransform([com[0], 0.0, com[1]]))
        m.SetTransform(f"{ROOT}/com_ground", RigidTransform([com[0], 0.0, GROUND]))
        q = plant.GetPositions(plant_context)
        wrench = self._port("foot_wrench_sensor", "foot_wrench", context)
        sample = types.SimpleNamespace(
            foot_wrench=np.reshape(wrench, (1, len(LEGS), len(WRENCH_FIELDS)))
        )
        soles = sole_trajectories(plant, q[None])
        zmp, in_contact = measured_zmp(sample, soles, self._threshold)
        m.SetProperty(f"{ROOT}/zmp", "visible", bool(np.isfinite(zmp[0])))
        if np.isfinite(zmp[0]):
            m.SetTransform(f"{ROOT}/zmp", RigidTransform([zmp[0], 0.0, GROUND]))
        lo, hi = support_polygon(soles, in_contact, self.built.support)
        if np.isfinite(lo[0]):
            line = np.array(
                [
                    [lo[0], -0.05, GROUND],
                    [hi[0], -0.05, GROUND],
                    [hi[0], 0.05, GROUND],
                    [lo[0], 0.05, GROUND],
                    [lo[0], -0.05, GROUND],
                ]
            ).T
            m.SetLine(f"{ROOT}/support", line, 3.0, ORANGE)
        m.SetProperty(f"{ROOT}/support", "visible", bool(np.isfinite(lo[0])))
        self._draw_push(context, plant_context)

        failures = int(self._port("controller", "diagnostics", context)[self._failures])
        done, total = scheduled_steps(self.built, context.get_time())
        parts = [f"t {int(context.get_time())} s"]
        if total:
            parts.append(f"step {done}/{total}")
        parts += [f"real-time {rate:.2f}x", f"QP failures {failures}"]
        if fall is not None:
            parts.append(f"FELL at {fall['time']:.2f} s ({fall['reason']}): press Reset")
        elif paused:
            parts.append("paused (Pause / resume)")
        if note:
            parts.append(note)
        self.set_status(" | ".join(parts))
        if fall is not None and not self._fell_drawn:  # the COM turns red
            m.SetObject(f"{ROOT}/com", Sphere(0.03), RED)
            self._fell_drawn = True

    def _draw_push(self, context, plant_context) -> None:
        force = float(self._port("push_injector", "push_force", context)[0])
        path = f"{ROOT}/push"
        if force == 0.0:
            self.meshcat.SetProperty(path, "visible", False)
            return
        X = self.built.plant.EvalBodyPoseInWorld(plant_context, self._torso)
        tip = X @ np.array([0.0, 0.0, self._height])
        length = ARROW_PER_NEWTON * force
        tail = tip - [length, 0.0, 0.0]
        head = 0.06 * np.sign(force)
        lines = np.array(
            [tail, tip, tip, tip - [head, 0, -0.04], tip, tip - [head, 0, 0.04]], dtype=float
        ).T
        self.meshcat.SetLineSegments(path, lines[:, ::2], lines[:, 1::2], 6.0, RED)
        self.meshcat.SetProperty(path, "visible", True)

    def set_status(self, text: str) -> None:
        if text == self._status:
            return
        if self._status is not None:
            self.meshcat.DeleteButton(self._status)
        self.meshcat.AddButton(text)
        self._status = text

    def close(self) -> None:
        if self._status is not None:
            self.meshcat.DeleteButton(self._status)
            self._status = None
