"""The foot-wrench sensor's work inside the controller's tick (issue 12, 3x real time): one
Python system a tick fewer, measured A/B in the closed loop with loop_variants.py.

    python diagrams/studies/loop_sensor_in_tick.py OUT [--rounds 8] [--seconds 3] [--same-bits]

writes two variant folders under OUT, both from today's package: OUT/today (the systems,
diagram.py, qp_controller.py and run.py as they are) and OUT/in_tick, where QpController
(this file's subclass) also measures the foot wrench in its tick (FootWrenchSensor.measure on
the plant's contact results and state) into two state groups of its own, its foot_wrench input
wired to that state's output (one tick old, as the sensor's held sample), the loggers and the
run monitor reading them there, no FootWrenchSensor system; then runs loop_variants.py on the
two (every logged array the same bits: --same-bits). A prototype for the controller's owner
(qp_controller.py, diagram.py), not the diagram's wiring: the folder's diagram.py is today's
with its sensor block replaced by text (it fails loudly when that text moves).
"""

from __future__ import annotations

import argparse
import functools
import shutil
import sys
from pathlib import Path

from drake_biped.systems.qp_controller import QpController as _QpController

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "drake_biped"
SYSTEMS = ("com_sensor", "foot_wrench_sensor", "lipm_mpc_planner", "push_injector")


class QpController(_QpController):
    """Today's controller measuring the foot wrench in its own tick (`wrench_sensor`: a
    FootWrenchSensor of the plant, not in the diagram, whose `measure` it calls) into its
    `measured_foot_wrench` and `other_contacts` state outputs, from its `contact_results` and
    `plant_state` inputs."""

    def __init__(self, *args, wrench_sensor=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.wrench_sensor = wrench_sensor
        contacts = wrench_sensor.GetInputPort("contact_results").Allocate()
        self._contacts = self.DeclareAbstractInputPort("contact_results", contacts)
        nx = self.robot.indices.nq + self.robot.indices.nv
        self._plant_state = self.DeclareVectorInputPort("plant_state", nx)
        self._wrench = self.DeclareDiscreteState(6)
        self._others = self.DeclareDiscreteState(1)
        self.DeclareStateOutputPort("measured_foot_wrench", self._wrench)
        self.DeclareStateOutputPort("other_contacts", self._others)

    def _tick(self, context, discrete_state):
        status = super()._tick(context, discrete_state)
        results = self._contacts.EvalAbstract(context).get_value()
        state = functools.partial(self._plant_state.Eval, context)
        wrench, others = self.wrench_sensor.measure(results, state)
        discrete_state.set_value(self._wrench, wrench)
        discrete_state.get_mutable_vector(self._others).SetAtIndex(0, float(others))
        return status


# diagram.py's text replaced in the in_tick variant: (old, new), each found exactly once.
_DIAGRAM = (
    (
        "            solve_fault=solve_faults(faults, cfg.period),\n        ),",
        "            solve_fault=solve_faults(faults, cfg.period),\n"
        "            wrench_sensor=FootWrenchSensor(plant, cfg.period),\n        ),",
    ),
    (
        '    sensor = builder.AddNamedSystem(\n        "foot_wrench_sensor", '
        "FootWrenchSensor(plant, cfg.period, moments=moments)\n    )\n"
        "    builder.Connect(plant.get_contact_results_output_port(), "
        'sensor.GetInputPort("contact_results"))\n'
        '    builder.Connect(state_port, sensor.GetInputPort("robot_state"))\n'
        '    if controller.HasInputPort("foot_wrench"):\n'
        '        builder.Connect(sensor.GetOutputPort("foot_wrench"), '
        'controller.GetInputPort("foot_wrench"))\n',
        "    controller.wrench_sensor = FootWrenchSensor(plant, cfg.period, moments=moments)\n"
        "    sensor = controller\n"
        "    builder.Connect(plant.get_contact_results_output_port(), "
        'sensor.GetInputPort("contact_results"))\n'
        '    builder.Connect(state_port, sensor.GetInputPort("plant_state"))\n'
        '    if controller.HasInputPort("foot_wrench"):\n'
        "        builder.Connect(\n"
        '            sensor.GetOutputPort("measured_foot_wrench"), '
        'controller.GetInputPort("foot_wrench")\n'
        "        )\n",
    ),
    (
        '"foot_wrench": sensor.GetOutputPort("foot_wrench"),',
        '"foot_wrench": sensor.GetOutputPort("measured_foot_wrench"),',
    ),
    (
        'builder.ExportOutput(sensor.GetOutputPort("foot_wrench"), "foot_wrench")',
        'builder.ExportOutput(sensor.GetOutputPort("measured_foot_wrench"), "foot_wrench")',
    ),
)
_RUN = (
    (
        '        self._sensor = built.diagram.GetSubsystemByName("foot_wrench_sensor")\n',
        '        self._sensor = built.diagram.GetSubsystemByName("controller")\n',
    ),
)


def _replaced(text: str, replacements) -> str:
    for old, new in replacements:
        if text.count(old) != 1:
            raise SystemExit(f"today's text moved: {old.splitlines()[0].strip()!r}")
        text = text.replace(old, new)
    return text


def write_variants(out: Path) -> list[str]:
    """The two variant folders under `out` (loop_variants.py's DIR,RUN_PY arguments)."""
    variants = []
    for name in ("today", "in_tick"):
        folder = out / name
        if folder.exists():
            shutil.rmtree(folder)
        folder.mkdir(parents=True)
        for module in SYSTEMS:
            shutil.copy(PACKAGE / "systems" / f"{module}.py", folder)
        diagram, run = (PACKAGE / "diagram.py").read_text(), (PACKAGE / "run.py").read_text()
        if name == "today":
            shutil.copy(PACKAGE / "systems" / "qp_controller.py", folder)
        else:
            diagram, run = _replaced(diagram, _DIAGRAM), _replaced(run, _RUN)
            controller = "from loop_sensor_in_tick import QpController  # noqa: F401\n"
            (folder / "qp_controller.py").write_text(controller)
        (folder / "diagram.py").write_text(diagram)
        (folder / "run.py").write_text(run)
        variants.append(f"{folder},{folder / 'run.py'}")
    return variants


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--same-bits", action="store_true")
    args = parser.parse_args(argv)
    variants = write_variants(args.out.resolve())
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import loop_variants

    flags = ["--rounds", str(args.rounds), "--seconds", str(args.seconds)]
    return loop_variants.main(variants + flags + (["--same-bits"] if args.same_bits else []))


if __name__ == "__main__":
    sys.exit(main())
