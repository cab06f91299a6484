"""Run records: the logs of a simulation as arrays, its summary, and where they are written.

This module owns the log format: `RunLog.save` writes log.npz and `load_log` reads it back, so
every figure and comparison can be redrawn from a saved record. A run directory holds
  log.npz        t, q, v, u, names, model_file, foot_wrench (T, 2, 3), diagnostics and their
                 names, output_tracking and the tracked outputs' names (the task's), ...
  summary.json   scenario, model, controller, solver, times, tick statistics, fall, metrics
  *.png          figures (figures.py), diagram.dot (and .svg when Graphviz is installed)
  meshcat.html   the static Meshcat recording, when visualizing with Meshcat
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from drake_biped.cli import InputFileError, UserInputError
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.model_params import LEGS
from drake_biped.plant import SOLE_FRAMES
from drake_biped.systems.com_sensor import com_states
from drake_biped.systems.foot_wrench_sensor import WRENCH_FIELDS


@dataclasses.dataclass
class RunLog:
    """Every logged signal on one time base (the control ticks)."""

    t: np.ndarray  # (T,) [s]
    q: np.ndarray  # (T, nq)
    v: np.ndarray  # (T, nv)
    u: np.ndarray  # (T, nu) [N m]
    foot_wrench: np.ndarray  # (T, 2, 3): [left, right] x (Fx, Fz, My about the sole point)
    diagnostics: np.ndarray  # (T, len(DIAGNOSTICS))
    other_contacts: np.ndarray  # (T,)
    q_names: list[str]
    v_names: list[str]
    u_names: list[str]
    model_file: str
    tracked: tuple[str, ...] = ()  # the names of output_tracking's outputs (the task's)
    extra: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)

    def diagnostic(self, name: str) -> np.ndarray:
        return self.diagnostics[:, DIAGNOSTICS.index(name)]

    def tracking(self) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
        """Per tracked output: (actual, desired, active) over the log; None if not logged."""
        data = self.extra.get("output_tracking")
        if data is None:
            return None
        k = len(self.tracked)
        return {
            name: (data[:, j], data[:, k + j], data[:, 2 * k + j] > 0.5)
            for j, name in enumerate(self.tracked)
        }

    def save(self, path: Path) -> None:
        np.savez_compressed(
            path,
            t=self.t,
            q=self.q,
            v=self.v,
            u=self.u,
            foot_wrench=self.foot_wrench,
            foot_wrench_legs=np.array(LEGS),
            foot_wrench_fields=np.array(WRENCH_FIELDS),
            diagnostics=self.diagnostics,
            diagnostics_names=np.array(DIAGNOSTICS),
            other_contacts=self.other_contacts,
            q_names=np.array(self.q_names),
            v_names=np.array(self.v_names),
            u_names=np.array(self.u_names),
            model_file=np.array(self.model_file),
            output_tracking_names=np.array(self.tracked),
            **self.extra,
        )


def collect_log(
    loggers: dict,
    context,
    plant: MultibodyPlant,
    model_file: str,
    tracked: tuple[str, ...],
    from_state_log: tuple[str, ...] = ("com",),
) -> RunLog:
    """Reads the diagram's VectorLogSinks (all sampled at the control period); `tracked`: the
    names of the controller's output_tracking outputs. The signals of `from_state_log`
    (BuiltDiagram.from_state_log: those of diagram.FROM_STATE_LOG the scenario logs; here only
    the COM, `plant`'s true one) are computed from the state log unless logged in the loop.
    The ZMP walk's references are computed by their stand-in loggers (plan_log.ReferenceLog:
    from the planner's plan logged at its re-plans)."""
    logs = {name: logger.FindLog(context) for name, logger in loggers.items()}
    length = min(log.num_samples() for log in logs.values())
    data = {name: log.data()[:, :length].T for name, log in logs.items()}
    nq = plant.num_positions()
    state = data["state"]
    if "com" in from_state_log and "com" not in data:
        data["com"] = com_states(plant, state)
    return RunLog(
        t=logs["state"].sample_times()[:length].copy(),
        q=state[:, :nq].copy(),
        v=state[:, nq:].copy(),
        u=data["actuation"].copy(),
        foot_wrench=data["foot_wrench"].reshape(length, len(LEGS), len(WRENCH_FIELDS)),
        diagnostics=data["diagnostics"].copy(),
        other_contacts=data["other_contacts"][:, 0].copy(),
        q_names=list(plant.GetPositionNames(add_model_instance_prefix=False)),
        v_names=list(plant.GetVelocityNames(add_model_instance_prefix=False)),
        u_names=list(plant.GetActuatorNames(add_model_instance_prefix=False)),
        model_file=model_file,
        tracked=tuple(tracked),
        extra={name: data[name] for name in data if name not in _STANDARD},
    )


_STANDARD = ("state", "actuation", "foot_wrench", "diagnostics", "other_contacts")
# log.npz's keys that are RunLog fields, not `extra` signals.
_SAVED_FIELDS = {
    "t",
    "q",
    "v",
    "u",
    "foot_wrench",
    "foot_wrench_legs",
    "foot_wrench_fields",
    "diagnostics",
    "diagnostics_names",
    "other_contacts",
    "q_names",
    "v_names",
    "u_names",
    "model_file",
    "output_tracking_names",
}


def load_log(path: Path) -> RunLog:
    """The RunLog of a log.npz written by RunLog.save."""
    if not Path(path).is_file():
        raise InputFileError(f"{path} not found: run the scenario first (apps/simulate.py)")
    with np.load(path) as data:
        names = [str(n) for n in data["diagnostics_names"]]
        if tuple(names) != DIAGNOSTICS:
            raise UserInputError(
                f"{path}: diagnostics {names} differ from this version's {list(DIAGNOSTICS)}: "
                "re-run the scenario"
            )
        return RunLog(
            t=data["t"],
            q=data["q"],
            v=data["v"],
            u=data["u"],
            foot_wrench=data["foot_wrench"],
            diagnostics=data["diagnostics"],
            other_contacts=data["other_contacts"],
            q_names=[str(n) for n in data["q_names"]],
            v_names=[str(n) for n in data["v_names"]],
            u_names=[str(n) for n in data["u_names"]],
            model_file=str(data["model_file"]),
            tracked=tuple(str(n) for n in data["output_tracking_names"]),
            extra={k: data[k] for k in data.files if k not in _SAVED_FIELDS},
        )


def com_trajectory(plant: MultibodyPlant, q: np.ndarray) -> np.ndarray:
    """(T, 2) COM x, z of the logged positions."""
    context = plant.CreateDefaultContext()
    com = np.empty((len(q), 2))
    for k, qk in enumerate(q):
        plant.SetPositions(context, qk)
        com[k] = plant.CalcCenterOfMassPositionInWorld(context)[[0, 2]]
    return com


def sole_trajectories(plant: MultibodyPlant, q: np.ndarray) -> np.ndarray:
    """(T, 2, 3): for [left, right], the sole point's x, z [m] and pitch (about -y) [rad]."""
    context = plant.CreateDefaultContext()
    frames = [plant.GetFrameByName(SOLE_FRAMES[leg]) for leg in LEGS]
    soles = np.empty((len(q), len(LEGS), 3))
    for k, qk in enumerate(q):
        plant.SetPositions(context, qk)
        for i, frame in enumerate(frames):
            X = frame.CalcPoseInWorld(context)
            R = X.rotation().matrix()
            soles[k, i] = (X.translation()[0], X.translation()[2], np.arctan2(R[2, 0], R[0, 0]))
    return soles


@dataclasses.dataclass
class LogKinematics:
    """What the logged positions imply, computed once per run for the metrics and figures."""

    com: np.ndarray  # (T, 2) COM x, z [m]
    soles: np.ndarray  # (T, 2, 3) [left, right] sole x, z [m], pitch [rad]


def log_kinematics(
    plant: MultibodyPlant, q: np.ndarray, com: np.ndarray | None = None
) -> LogKinematics:
    """The kinematics of the logged positions `q`; `com`: the log's COM (T, 4) when it has one
    (collect_log's, from the same states with the same calls: com_trajectory's bits), else
    computed from q. A log's COM that is not the plant's at the first sample is computed again
    (records from before diagram.FROM_STATE_LOG logged the controller's estimate: under a
    model error, the model's COM)."""
    if com is not None and len(q):
        if not np.array_equal(com[0, :2], com_trajectory(plant, q[:1])[0]):
            com = None
    com_xz = com_trajectory(plant, q) if com is None else com[:, :2].copy()
    return LogKinematics(com=com_xz, soles=sole_trajectories(plant, q))


TICK_KEYS = ("tick_median_us", "tick_p99_us", "qp_solve_median_us", "qp_solve_p99_us")


def tick_statistics(log: RunLog) -> dict[str, float]:
    ticks = log.diagnostic("tick_time")[1:] * 1e6  # the first tick includes initialization
    solves = log.diagnostic("qp_solve_time")[1:] * 1e6
    if len(ticks) == 0:  # a run stopped at its first tick
        return {key: float("nan") for key in TICK_KEYS}
    return {
        "tick_median_us": float(np.median(ticks)),
        "tick_p99_us": float(np.percentile(ticks, 99)),
        "qp_solve_median_us": float(np.median(solves)),
        "qp_solve_p99_us": float(np.percentile(solves, 99)),
    }


def write_summary(path: Path, summary: dict) -> None:
    path.write_text(json.dumps(summary, indent=2, default=_jsonable) + "\n")


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if dataclasses.is_dataclass(value):
        return dataclasses.asdict(value)
    return str(value)
