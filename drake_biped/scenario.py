"""Typed scenarios: YAML files in diagrams/ loaded into dataclasses with yaml_load_typed.

Like Drake's hardware_sim scenarios, a scenario nests Drake's own configs (MultibodyPlantConfig,
SimulatorConfig, VisualizationConfig) beside the project's. A key the schema does not know, a
value of the wrong type or a missing model file fails with `ScenarioError` naming the key path or
the file.
"""

import dataclasses
import typing
from pathlib import Path

from pydrake.common.yaml import yaml_load, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig
from pydrake.visualization import VisualizationConfig

from drake_biped.clf_qp import ClfQpConfig
from drake_biped.contact_mode import ContactSwitchConfig
from drake_biped.gait import GaitConfig
from drake_biped.lipm_mpc_problem import MpcConfig
from drake_biped.plant import DEFAULT_MODEL, ModelFileError, resolve_model
from drake_biped.qp import QP_SOLVERS
from drake_biped.unified_qp import SYNTHESIS_ZMP

CONTROLLER_KINDS = ("stand", "zmp_walking", "unified_qp")


class ScenarioError(ValueError):
    """A scenario file is malformed: the message names the file and the key or value at fault."""


@dataclasses.dataclass
class InitialPose:
    """A double-support stance: soles flat, torso upright, knees bent."""

    hip_height: float = 0.80  # hip joint above the ground [m] (legs are 0.81 m + ankle)
    com_ahead_of_ankle: float = 0.03  # COM x ahead of the ankles [m]
    ankle_x: float = 0.0  # both ankles' x [m]


@dataclasses.dataclass
class ControllerConfig:
    kind: str = "stand"  # one of CONTROLLER_KINDS
    period: float = 0.001  # control tick [s]
    qp: ClfQpConfig = dataclasses.field(default_factory=ClfQpConfig)
    switching: ContactSwitchConfig = dataclasses.field(default_factory=ContactSwitchConfig)
    # unified_qp only: which ZMP enters the synthesis equality (unified_qp.SYNTHESIS_ZMP).
    synthesis_zmp: str = "next_tick"


@dataclasses.dataclass
class PlannerConfig:
    """The LIPM-MPC's settings (MpcConfig less the COM height, which comes from the robot)."""

    dt: float = 0.1  # MPC sampling time [s] (Table 1)
    horizon_steps: int = 30  # N: a 3 s horizon (Table 1)
    w1: float = 1.0  # weight on the ZMP rate (COM_replan.m's w1)
    cost: str = "eq36"  # "eq36" (ZMP tracking) or "source" (COM_replan.m's COM terms)
    w2: float = 0.1  # eq36: on ZMP tracking; source: on the COM position (COM_replan.m's w2)
    w3: float = 0.1  # source only: on the COM velocity (COM_replan.m's w3)
    w_goal: float = 10.0  # weight on the soft COM goal
    terminal_constraints: bool = False  # COM position and velocity equalities at the horizon end
    discretization: str = "exact"  # "exact" or "euler" (eq. 26)
    solver: str = "clarabel"  # "clarabel" or "osqp"
    replan_period: float = 0.1  # [s]; the control period re-plans every tick

    def mpc_config(self, com_height: float) -> MpcConfig:
        """The MpcConfig of these settings for a LIPM of COM height z0 = com_height [m]."""
        return MpcConfig(
            com_height=com_height,
            dt=self.dt,
            horizon_steps=self.horizon_steps,
            w1=self.w1,
            cost=self.cost,
            w2=self.w2,
            w3=self.w3,
            w_goal=self.w_goal,
            terminal_constraints=self.terminal_constraints,
            discretization=self.discretization,
            solver=self.solver,
        )


@dataclasses.dataclass
class PushConfig:
    """A horizontal push on the torso; none when force is 0."""

    force: float = 0.0  # [N], along +x
    start: float = 0.0  # [s]
    duration: float = 0.0  # [s]
    height: float = 0.25  # point of application above the hip [m]


@dataclasses.dataclass
class Metrics:
    """Thresholds the run record is judged by."""

    fall_hip_height: float = 0.45  # a fall: the hip below this height [m]


def _default_plant_config() -> MultibodyPlantConfig:
    return MultibodyPlantConfig(
        time_step=0.001,
        discrete_contact_approximation="lagged",  # the SAP family (DRAKE_NOTES)
        contact_model="point",
    )


@dataclasses.dataclass
class Scenario:
    name: str = "unnamed"  # names the run's output folder
    model: str = DEFAULT_MODEL  # model file: package://drake_biped/... or a path
    plant_config: MultibodyPlantConfig = dataclasses.field(default_factory=_default_plant_config)
    simulator_config: SimulatorConfig = dataclasses.field(default_factory=SimulatorConfig)
    initial_pose: InitialPose = dataclasses.field(default_factory=InitialPose)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    gait: GaitConfig = dataclasses.field(default_factory=GaitConfig)  # walking only
    planner: PlannerConfig = dataclasses.field(default_factory=PlannerConfig)  # walking only
    push: PushConfig = dataclasses.field(default_factory=PushConfig)
    visualization: VisualizationConfig = dataclasses.field(default_factory=VisualizationConfig)
    metrics: Metrics = dataclasses.field(default_factory=Metrics)
    duration: float = 10.0  # simulated time [s]
    seed: int = 0  # for anything random (none yet in the ZMP half)


def _fields_of(schema) -> dict[str, typing.Any] | None:
    """{name: type} of a dataclass or of a Drake config class (which lists `__fields__`)."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return None


def _check_keys(data, schema, path: str) -> None:
    """Raises ScenarioError for the first key that `schema` does not have, with its path."""
    fields = _fields_of(schema)
    if fields is None or not isinstance(data, dict):
        return
    for key, value in data.items():
        if key not in fields:
            raise ScenarioError(
                f"unknown key {path + key!r}; {path.rstrip('.') or 'the scenario'} takes: "
                f"{', '.join(fields)}"
            )
        field_type = fields[key]
        args = [a for a in typing.get_args(field_type) if a is not type(None)]
        field_type = args[0] if len(args) == 1 else field_type
        _check_scalar(value, field_type, path + key)
        _check_keys(value, field_type, f"{path}{key}.")


def _check_scalar(value, field_type, key: str) -> None:
    if field_type is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif field_type in (int, str, bool):
        ok = isinstance(value, field_type) and not (field_type is int and isinstance(value, bool))
    else:
        return
    if not ok:
        raise ScenarioError(
            f"{key!r} must be a {field_type.__name__}, got {value!r} ({type(value).__name__})"
        )


def _check_timing(scenario: Scenario, source: str) -> None:
    if scenario.simulator_config.start_time != 0.0:
        raise ScenarioError(
            f"{source}: simulator_config.start_time must be 0 (the gait schedule and the "
            f"controllers run on absolute time), got {scenario.simulator_config.start_time}"
        )
    period, step = scenario.controller.period, scenario.plant_config.time_step
    if not period > 0:
        raise ScenarioError(f"{source}: controller.period must be positive, got {period}")
    if step > 0 and abs(period / step - round(period / step)) > 1e-9:
        raise ScenarioError(
            f"{source}: controller.period {period} s must be a multiple of "
            f"plant_config.time_step {step} s (ticks off the plant's grid read stale states)"
        )
    if not scenario.metrics.fall_hip_height > 0:
        raise ScenarioError(f"{source}: metrics.fall_hip_height must be positive")


def _check_walking(scenario: Scenario, source: str) -> None:
    """The planner's settings (checked by building its config) and one rule across sections:
    the MPC plans the ZMP inside bounds the CLF-QP also allows."""
    try:
        scenario.planner.mpc_config(com_height=0.6)  # any plausible z0: the robot's is unknown yet
    except ValueError as e:
        raise ScenarioError(f"{source}: planner: {e}") from e
    if scenario.controller.kind == "zmp_walking" and not scenario.planner.replan_period > 0:
        raise ScenarioError(f"{source}: planner.replan_period must be positive")
    gait, qp = scenario.gait, scenario.controller.qp
    if gait.zmp_back < qp.zmp_back or gait.zmp_front > qp.zmp_front:
        raise ScenarioError(
            f"{source}: the MPC's ZMP bounds gait.zmp_back/zmp_front ({gait.zmp_back}, "
            f"{gait.zmp_front}) must lie within the CLF-QP's controller.qp.zmp_back/zmp_front "
            f"({qp.zmp_back}, {qp.zmp_front})"
        )


def validate(scenario: Scenario, source: str) -> Scenario:
    # yaml_load_typed assigns fields after construction: rebuild the configs that check
    # themselves in __post_init__ so that their checks see the loaded values.
    for key, value in (
        ("gait", scenario.gait),
        ("controller.qp", scenario.controller.qp),
        ("controller.switching", scenario.controller.switching),
    ):
        try:
            dataclasses.replace(value)
        except ValueError as e:
            raise ScenarioError(f"{source}: {key}: {e}") from e
    _check_timing(scenario, source)
    if scenario.controller.kind != "stand":
        _check_walking(scenario, source)
    if scenario.controller.kind not in CONTROLLER_KINDS:
        raise ScenarioError(
            f"{source}: controller.kind {scenario.controller.kind!r} is not one of "
            f"{', '.join(CONTROLLER_KINDS)}"
        )
    if scenario.controller.synthesis_zmp not in SYNTHESIS_ZMP:
        raise ScenarioError(
            f"{source}: controller.synthesis_zmp {scenario.controller.synthesis_zmp!r} is not one "
            f"of {', '.join(SYNTHESIS_ZMP)}"
        )
    if scenario.controller.qp.solver not in QP_SOLVERS:
        raise ScenarioError(
            f"{source}: controller.qp.solver {scenario.controller.qp.solver!r} is not one of "
            f"{', '.join(QP_SOLVERS)}"
        )
    if not scenario.duration > 0:
        raise ScenarioError(f"{source}: duration must be positive, got {scenario.duration}")
    try:
        resolve_model(scenario.model)
    except ModelFileError as e:
        raise ScenarioError(f"{source}: model: {e}") from e
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Loads and validates a scenario file (yaml_load_typed on the Scenario schema)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file {str(path)!r} not found")
    text = path.read_text()
    return load_scenario_string(text, source=str(path), default_name=path.stem)


def load_scenario_string(text: str, source: str = "<string>", default_name: str = "") -> Scenario:
    try:
        raw = yaml_load(data=text) or {}
    except RuntimeError as e:
        raise ScenarioError(f"{source}: not valid YAML: {e}") from e
    try:
        _check_keys(raw, Scenario, "")
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from e
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except (RuntimeError, ValueError, TypeError) as e:
        raise ScenarioError(f"{source}: {e}") from e
    if "name" not in raw and default_name:
        scenario = dataclasses.replace(scenario, name=default_name)
    return validate(scenario, source)
