"""Typed scenarios: YAML files in diagrams/ loaded into dataclasses with yaml_load_typed.

Like Drake's hardware_sim scenarios, a scenario nests Drake's own configs (MultibodyPlantConfig,
SimulatorConfig, VisualizationConfig) beside the project's. The task is a tagged variant
(`task: !ZmpWalking {...}`, the variants of tasks/registry.py), the push trigger too (`!AtTime`,
`!AtPhase`, `!OnDemand`). A key the schema (or the chosen variant) does not know, a value of the
wrong type or a missing model file fails with `ScenarioError` naming the key path or the file.
"""

import dataclasses
import math
import re
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load, yaml_load_typed
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.visualization import VisualizationConfig

from drake_biped.cli import UserInputError, one_line
from drake_biped.control.clf_qp import ClfQpConfig
from drake_biped.control.qp import QP_SOLVERS
from drake_biped.model_params import FRICTION
from drake_biped.plant import DEFAULT_MODEL, ModelFileError, make_control_plant
from drake_biped.pose import PoseError, standing_pose
from drake_biped.tasks.registry import TaskConfig, check_task
from drake_biped.tasks.stand import Stand


class ScenarioError(UserInputError):
    """A scenario file is malformed: the message names the file and the key or value at fault."""


@dataclasses.dataclass
class InitialPose:
    """A double-support stance: soles flat, torso upright, knees bent."""

    hip_height: float = 0.80  # hip joint above the ground [m] (legs are 0.81 m + ankle)
    com_ahead_of_ankle: float = 0.03  # COM x ahead of the ankles [m]
    ankle_x: float = 0.0  # both ankles' x [m]


@dataclasses.dataclass
class ControllerConfig:
    """The one QP controller (systems/qp_controller.py), whatever its task."""

    period: float = 0.001  # control tick [s]
    qp: ClfQpConfig = dataclasses.field(default_factory=ClfQpConfig)


# ---- push triggers ---------------------------------------------------------------------------
@dataclasses.dataclass
class AtTime:
    """The push starts at a time."""

    time: float = 0.0  # [s]


@dataclasses.dataclass
class AtPhase:
    """The push starts when the task's phase tau first reaches `tau` (the chapter's push at
    rho(theta) = 0.21); only for a task with a phase (tasks/registry.py). With `step`, only on
    that step: the task's step count (walking_state `steps`, the touchdowns since the start;
    the initial step is 0) must equal it, so the push lands on a chosen step after the gait
    has settled. tau is in the task's units: seconds for the human-inspired walk."""

    tau: float = 0.0
    step: int | None = None  # None: the first step on which tau is reached


@dataclasses.dataclass
class OnDemand:
    """The push starts on request: each increment of the push injector's `push_request` input
    (a count, e.g. a live app's clicks) starts one push of `force` for `duration`
    (systems/push_injector.py)."""


@dataclasses.dataclass
class PushConfig:
    """A horizontal push on the torso; none when force is 0 (unless triggered on demand)."""

    force: float = 0.0  # [N], along +x
    trigger: AtTime | AtPhase | OnDemand = dataclasses.field(default_factory=AtTime)
    duration: float = 0.0  # [s]
    # The point of application: this far above the hip along the torso's axis, in the torso
    # frame (it turns with the torso; the force stays along world +x) [m]. The torso's COM is
    # 0.24 m above the hip on set B (models/amber3_human.urdf).
    height: float = 0.25


@dataclasses.dataclass
class Metrics:
    """Thresholds the run record is judged by."""

    fall_hip_height: float = 0.45  # a fall: the hip below this height [m]


@dataclasses.dataclass
class Faults:
    """Faults and model errors injected into a run (issue 14); the defaults inject none.

    `seed` is a run's only source of randomness (noise, random NaNs, failed solves): each draw
    is a function of (seed, tick), so the same scenario gives the same run bit for bit.
    - The controller's model (its RobotModel, a modified copy: the plant keeps the model
      file's; fault_injection.py): `torso_mass_error`, `com_offset_x`, `com_offset_z`.
    - The measured state (systems/sensor_faults.py, between the plant's state and the
      controller's robot_state; the separate planner's COM sensor reads it too, with the
      controller's model; the foot wrench sensor and the logged COM read the true state):
      `velocity_noise`, `delay_ticks`, `nan_times`, `nan_rate`.
    - The plant: `ground_friction` (the controller keeps controller.qp.friction).
    - The solver: `qp_failure_rate` (the controller holds the last torques and counts it as
      a failed solve).
    """

    seed: int = 0
    torso_mass_error: float = 0.0  # relative: 0.1 = the controller's torso is 10 % heavier
    com_offset_x: float = 0.0  # [m] every link's COM in the controller's model, along body x
    com_offset_z: float = 0.0  # [m] and along body z
    velocity_noise: float = 0.0  # [rad/s] std of Gaussian white noise on each joint velocity
    delay_ticks: int = 0  # the controller sees the state this many control ticks late
    # [s] the measured first joint velocity is NaN at the control tick at each of these times
    nan_times: list[float] = dataclasses.field(default_factory=list)
    nan_rate: float = 0.0  # and on this share of the ticks (seeded)
    # The sole-ground Coulomb friction the plant simulates (None: the model's 1.0).
    ground_friction: float | None = None
    qp_failure_rate: float = 0.0  # share of ticks whose QP solve is made to fail (seeded)


@dataclasses.dataclass
class LoggingConfig:
    """What a run logs (the diagram's VectorLogSinks, BuiltDiagram.loggers) and how often.

    `signals` None logs every signal of the scenario: state, actuation, diagnostics,
    foot_wrench, other_contacts, output_tracking, com, push_force (a pushed run) and the
    task's own (e.g. zmp_reference, centroidal_momentum). A run record (apps/simulate.py,
    records.collect_log) needs state, actuation, diagnostics, foot_wrench and other_contacts;
    a push-robustness run is judged by state, diagnostics and centroidal_momentum
    (analysis/sweep.py). The COM is not logged in the loop: the record computes it from the
    state log (diagram.FROM_STATE_LOG), the ZMP walk's references from the planner's plan
    logged at its re-plans (systems/plan_log.py). Fewer loggers cost less per plant step, and none
    changes the simulated trajectory.
    """

    signals: list[str] | None = None  # None: all
    period: float | None = None  # [s], a multiple of plant_config.time_step; None: the control's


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
    task: TaskConfig = dataclasses.field(default_factory=Stand)  # what the controller does
    push: PushConfig = dataclasses.field(default_factory=PushConfig)
    visualization: VisualizationConfig = dataclasses.field(default_factory=VisualizationConfig)
    metrics: Metrics = dataclasses.field(default_factory=Metrics)
    duration: float = 10.0  # simulated time [s]
    faults: Faults = dataclasses.field(default_factory=Faults)  # none by default
    logging: LoggingConfig = dataclasses.field(default_factory=LoggingConfig)  # all, each tick


def _fields_of(schema) -> dict[str, typing.Any] | None:
    """{name: type} of a dataclass or of a Drake config class (which lists `__fields__`)."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return None


def _variant(data, field_type, path: str):
    """The schema of a tagged union's value (`!Name {...}`; untagged: the first variant)."""
    options = [a for a in typing.get_args(field_type) if a is not type(None)]
    if len(options) <= 1 or not all(dataclasses.is_dataclass(a) for a in options):
        return options[0] if len(options) == 1 else field_type
    tag = data.get("_tag") if isinstance(data, dict) else None
    if tag is None:
        return options[0]
    for option in options:
        if tag == f"!{option.__name__}":
            return option
    names = ", ".join(f"!{a.__name__}" for a in options)
    raise ScenarioError(f"{path.rstrip('.')!r}: unknown variant {tag}; choose one of {names}")


def _check_keys(data, schema, path: str) -> None:
    """Raises ScenarioError for the first key that `schema` does not have, with its path."""
    fields = _fields_of(schema)
    if fields is None or data is None:
        return
    if not isinstance(data, dict):
        raise ScenarioError(
            f"{path.rstrip('.') or 'the scenario'!r} must be a mapping of keys "
            f"({', '.join(fields) or 'none'}), got {data!r}"
        )
    where = path.rstrip(".") or "the scenario"
    if "_tag" in data:
        where += f" (!{schema.__name__})"
    for key, value in data.items():
        if key == "_tag":
            continue
        if key not in fields:
            raise ScenarioError(
                f"unknown key {path + key!r}; {where} takes: {', '.join(fields) or 'no keys'}"
            )
        _check_value(value, fields[key], path + key)


def _check_value(value, field_type, key: str) -> None:
    if value is None and type(None) in typing.get_args(field_type):
        return  # an optional field left empty
    if typing.get_origin(field_type) is list:
        if not isinstance(value, list):
            raise ScenarioError(f"{key!r} must be a list, got {value!r}")
        (item_type,) = typing.get_args(field_type)
        for i, item in enumerate(value):
            _check_value(item, item_type, f"{key}[{i}]")
        return
    field_type = _variant(value, field_type, key)
    _check_scalar(value, field_type, key)
    _check_keys(value, field_type, f"{key}.")


def check_keys(data, schema) -> None:
    """Raises ScenarioError for the first unknown key, wrong scalar type, non-finite number or
    misplaced scalar of `data` (a yaml_load result) against the dataclass `schema`, naming the
    key's path; for any typed YAML file of the project (a scenario, a sweep)."""
    _check_keys(data, schema, "")


def _check_scalar(value, field_type, key: str) -> None:
    if field_type is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok and not math.isfinite(value):
            raise ScenarioError(f"{key!r} must be a finite number, got {value!r}")
    elif field_type in (int, str, bool):
        ok = isinstance(value, field_type) and not (field_type is int and isinstance(value, bool))
    else:
        return
    if not ok:
        raise ScenarioError(
            f"{key!r} must be a {field_type.__name__}, got {value!r} ({type(value).__name__})"
            + (_unsigned_exponent_hint(value) if field_type is float else "")
        )


def _unsigned_exponent_hint(value) -> str:
    """What to write instead of a number YAML took for text: YAML 1.1 (Drake's yaml_load) reads
    `1.0e6` as a string, its exponent needs a sign (`1.0e+6`)."""
    if not isinstance(value, str):
        return ""
    try:
        number = float(value)
    except ValueError:
        return ""
    if not math.isfinite(number) or "e" not in value.lower():
        return ""
    signed = re.sub(r"[eE](\d)", r"e+\1", value.strip())
    return f": YAML reads an exponent without a sign as text, write {number!r} or {signed}"


def _check_drake_configs(scenario: Scenario, source: str) -> None:
    """Drake's own configs, applied to throwaway systems (Drake names the bad value)."""
    if not scenario.plant_config.time_step > 0:
        raise ScenarioError(
            f"{source}: plant_config.time_step must be positive (a discrete plant), "
            f"got {scenario.plant_config.time_step}"
        )
    try:
        AddMultibodyPlant(scenario.plant_config, DiagramBuilder())
    except RuntimeError as e:
        raise ScenarioError(f"{source}: plant_config: {one_line(e)}") from e
    try:
        ApplySimulatorConfig(scenario.simulator_config, Simulator(ConstantVectorSource([0.0])))
    except RuntimeError as e:
        raise ScenarioError(f"{source}: simulator_config: {one_line(e)}") from e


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


def _check_logging(scenario: Scenario, source: str) -> None:
    """The logging period on the plant's grid (the signals are the diagram's to check)."""
    period, step = scenario.logging.period, scenario.plant_config.time_step
    if period is None:
        return
    if not (period > 0 and math.isfinite(period)):
        raise ScenarioError(f"{source}: logging.period must be positive, got {period}")
    if abs(period / step - round(period / step)) > 1e-9:
        raise ScenarioError(
            f"{source}: logging.period {period} s must be a multiple of plant_config.time_step "
            f"{step} s"
        )


def _check_faults(faults: Faults, source: str) -> None:
    """Each fault option within its documented range (a one-line ScenarioError otherwise)."""
    ranges = (  # (key, value, ok, what it must be)
        ("seed", faults.seed, 0 <= faults.seed < 2**63, "a non-negative integer"),
        (
            "torso_mass_error",
            faults.torso_mass_error,
            -1 < faults.torso_mass_error <= 1,
            "in (-1, 1] (a relative error)",
        ),
        ("com_offset_x", faults.com_offset_x, abs(faults.com_offset_x) <= 0.1, "within 0.1 m"),
        ("com_offset_z", faults.com_offset_z, abs(faults.com_offset_z) <= 0.1, "within 0.1 m"),
        (
            "velocity_noise",
            faults.velocity_noise,
            0 <= faults.velocity_noise <= 10,
            "in [0, 10] rad/s",
        ),
        ("delay_ticks", faults.delay_ticks, 0 <= faults.delay_ticks <= 100, "in [0, 100]"),
        ("nan_rate", faults.nan_rate, 0 <= faults.nan_rate <= 1, "in [0, 1]"),
        ("qp_failure_rate", faults.qp_failure_rate, 0 <= faults.qp_failure_rate <= 1, "in [0, 1]"),
    )
    for key, value, ok, what in ranges:
        if not ok:
            raise ScenarioError(f"{source}: faults.{key} must be {what}, got {value}")
    for i, t in enumerate(faults.nan_times):
        if not t >= 0:
            raise ScenarioError(f"{source}: faults.nan_times[{i}] must be >= 0 s, got {t}")
    mu = faults.ground_friction
    if mu is not None and not 0 < mu < 2 * FRICTION:  # Drake combines it with the soles'
        raise ScenarioError(
            f"{source}: faults.ground_friction must be in (0, {2 * FRICTION:g}) (the soles' "
            f"{FRICTION:g} combined with the ground's), got {mu}"
        )


def validate(scenario: Scenario, source: str) -> Scenario:
    # yaml_load_typed assigns fields after construction: rebuild the configs that check
    # themselves in __post_init__ so that their checks see the loaded values.
    checked = [("controller.qp", scenario.controller.qp)]
    for f in dataclasses.fields(scenario.task):  # whatever configs the task variant holds
        value = getattr(scenario.task, f.name)
        if dataclasses.is_dataclass(value):
            checked.append((f"task.{f.name}", value))
    for key, value in checked:
        try:
            dataclasses.replace(value)
        except ValueError as e:
            raise ScenarioError(f"{source}: {key}: {e}") from e
    _check_drake_configs(scenario, source)
    _check_timing(scenario, source)
    _check_faults(scenario.faults, source)
    _check_logging(scenario, source)
    try:
        check_task(scenario)
    except ValueError as e:
        raise ScenarioError(f"{source}: {e}") from e
    if scenario.controller.qp.solver not in QP_SOLVERS:
        raise ScenarioError(
            f"{source}: controller.qp.solver {scenario.controller.qp.solver!r} is not one of "
            f"{', '.join(QP_SOLVERS)}"
        )
    if not scenario.duration > 0:
        raise ScenarioError(f"{source}: duration must be positive, got {scenario.duration}")
    try:
        plant = make_control_plant(scenario.model)  # parses the file: a bad model fails here
    except ModelFileError as e:
        raise ScenarioError(f"{source}: model: {e}") from e
    pose = scenario.initial_pose
    try:
        standing_pose(plant, pose.hip_height, pose.com_ahead_of_ankle, pose.ankle_x)
    except PoseError as e:
        raise ScenarioError(f"{source}: initial_pose: {e}") from e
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
    except (RuntimeError, yaml.YAMLError) as e:
        raise ScenarioError(f"{source}: not valid YAML: {one_line(e)}") from e
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: a scenario is a mapping of keys (name:, task:, ...)")
    try:
        _check_keys(raw, Scenario, "")
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from e
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:  # (a misshapen value)
        raise ScenarioError(f"{source}: {one_line(e)}") from e
    if "name" not in raw and default_name:
        scenario = dataclasses.replace(scenario, name=default_name)
    return validate(scenario, source)
