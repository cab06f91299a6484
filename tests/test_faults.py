"""Faults and model errors (issue 14, scenario `faults:`): each option's effect, on fast paths.

The sensor-fault system's output for known inputs (noise statistics, an exact one-tick delay,
NaN at the chosen tick), the controller holding and counting on a NaN and on an injected
failed solve, the model-error robot against the plant, the ground friction, the range checks
and the faulted run's repeatability.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.control.robot_model import RobotModel
from drake_biped.diagram import build_diagram
from drake_biped.fault_injection import (
    INJECTED_FAILURE,
    InjectedSolveFailures,
    controller_robot,
    failed_solution,
)
from drake_biped.model_params import FRICTION
from drake_biped.plant import DEFAULT_MODEL, robot_indices
from drake_biped.run import simulate
from drake_biped.scenario import Faults, ScenarioError, load_scenario_string
from drake_biped.systems.sensor_faults import SensorFaults

PERIOD = 0.25  # a binary fraction: the test's tick times are exact


@pytest.fixture(scope="module")
def indices(robot):
    return robot.indices


def _state_size(indices) -> int:
    return indices.nq + indices.nv


def _output_at(system: SensorFaults, x: np.ndarray, t: float) -> np.ndarray:
    context = system.CreateDefaultContext()
    context.SetTime(t)
    system.get_input_port(0).FixValue(context, x)
    return system.GetOutputPort("measured_state").Eval(context).copy()


def test_no_fault_passes_the_state_through(indices):
    x = np.arange(_state_size(indices), dtype=float)
    system = SensorFaults(indices, PERIOD)
    np.testing.assert_array_equal(_output_at(system, x, 3 * PERIOD), x)


def test_velocity_noise_has_the_set_statistics_on_joint_velocities_only(indices):
    sigma, ticks = 0.05, 3000
    x = np.linspace(-1.0, 1.0, _state_size(indices))
    system = SensorFaults(indices, PERIOD, seed=7, velocity_noise=sigma)
    joint_v = indices.nq + np.asarray(indices.joint_v)
    others = np.setdiff1d(np.arange(x.size), joint_v)
    noise = np.array([_output_at(system, x, k * PERIOD) - x for k in range(ticks)])
    np.testing.assert_array_equal(noise[:, others], 0.0)  # q and the base's v untouched
    samples = noise[:, joint_v]
    # 3000 x 6 draws: the sample std is within 3 % of sigma, the mean within 4 sigma / sqrt(n).
    assert samples.std() == pytest.approx(sigma, rel=0.03)
    assert abs(samples.mean()) < 4 * sigma / np.sqrt(samples.size)
    # Uncorrelated from tick to tick (white) and across joints.
    assert abs(np.corrcoef(samples[1:, 0], samples[:-1, 0])[0, 1]) < 0.06
    assert abs(np.corrcoef(samples[:, 0], samples[:, 1])[0, 1]) < 0.06


def test_noise_is_a_function_of_seed_and_tick_alone(indices):
    x = np.zeros(_state_size(indices))
    a = SensorFaults(indices, PERIOD, seed=1, velocity_noise=0.1)
    b = SensorFaults(indices, PERIOD, seed=1, velocity_noise=0.1)
    c = SensorFaults(indices, PERIOD, seed=2, velocity_noise=0.1)
    np.testing.assert_array_equal(_output_at(a, x, 5 * PERIOD), _output_at(b, x, 5 * PERIOD))
    # Within one tick the draw is the same; the next tick and another seed draw anew.
    np.testing.assert_array_equal(
        _output_at(a, x, 5 * PERIOD), _output_at(a, x, 5 * PERIOD + 0.1 * PERIOD)
    )
    assert not np.array_equal(_output_at(a, x, 5 * PERIOD), _output_at(a, x, 6 * PERIOD))
    assert not np.array_equal(_output_at(a, x, 5 * PERIOD), _output_at(c, x, 5 * PERIOD))


def test_nan_lands_on_the_chosen_tick_only_in_the_first_joint_velocity(indices):
    x = np.ones(_state_size(indices))
    system = SensorFaults(indices, PERIOD, nan_times=(2 * PERIOD,))
    for k in range(6):
        y = _output_at(system, x, k * PERIOD)
        if k == 2:
            bad = np.flatnonzero(~np.isfinite(y))
            np.testing.assert_array_equal(bad, [indices.nq + indices.joint_v[0]])
        else:
            np.testing.assert_array_equal(y, x)


def test_nan_rate_hits_the_set_share_of_ticks(indices):
    x = np.zeros(_state_size(indices))
    system = SensorFaults(indices, PERIOD, seed=3, nan_rate=0.05)
    hits = [not np.isfinite(_output_at(system, x, k * PERIOD)).all() for k in range(4000)]
    assert np.mean(hits) == pytest.approx(0.05, abs=0.012)


class _Clock(LeafSystem):
    """Outputs t * ones(n): a state whose value tells when it was sampled."""

    def __init__(self, n: int):
        super().__init__()
        self.DeclareVectorOutputPort(
            "x", n, lambda c, out: out.SetFromVector(c.get_time() * np.ones(n))
        )


@pytest.mark.parametrize("delay_ticks", [1, 3])
def test_the_delay_is_exact_in_control_ticks(indices, delay_ticks):
    """What a controller ticking at k * PERIOD reads: the state of tick k - delay_ticks (the
    oldest sample before that many exist, the input itself at initialization)."""
    n = _state_size(indices)
    builder = DiagramBuilder()
    clock = builder.AddSystem(_Clock(n))
    sensor = builder.AddSystem(SensorFaults(indices, PERIOD, delay_ticks=delay_ticks))
    builder.Connect(clock.get_output_port(0), sensor.get_input_port(0))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    port = sensor.GetOutputPort("measured_state")
    simulator.Initialize()  # the initialization sample at t = 0
    for k in range(1, 8):
        simulator.AdvanceTo(k * PERIOD)  # the tick at k * PERIOD has not been processed yet
        measured = port.Eval(sensor.GetMyContextFromRoot(context))
        np.testing.assert_array_equal(measured, max(k - delay_ticks, 0) * PERIOD * np.ones(n))


def _stand(faults: str, duration: float = 0.03) -> str:
    return f"task: !Stand {{}}\nduration: {duration}\nfaults: {{{faults}}}\n"


def _held_ticks(log) -> np.ndarray:
    """Log samples whose tick failed (sample i holds the outcome of the tick at t[i - 1])."""
    return np.flatnonzero(np.diff(log.diagnostic("num_failures")) > 0) + 1


def test_the_controller_holds_and_counts_on_a_nan_in_the_measured_state():
    log = simulate(load_scenario_string(_stand("nan_times: [0.01]")), progress=False).log
    held = _held_ticks(log)
    np.testing.assert_array_equal(held, [11])  # the tick at 0.010 s, shown at 0.011 s
    assert log.diagnostic("num_failures")[-1] == 1
    assert log.diagnostic("qp_ok")[11] == 0.0
    np.testing.assert_array_equal(log.u[11], log.u[10])  # held bit for bit
    assert np.abs(log.u[12] - log.u[11]).max() > 0  # and solved again at the next tick
    assert np.isfinite(log.q).all() and np.isfinite(log.u).all()


def test_injected_solve_failures_are_held_and_counted_on_the_drawn_ticks():
    seed, rate = 1, 0.1
    scenario = load_scenario_string(_stand(f"qp_failure_rate: {rate}, seed: {seed}"))
    log = simulate(scenario, progress=False).log
    injected = InjectedSolveFailures(seed, rate, scenario.controller.period)
    assert not injected.fails(0.0)  # (else the two ticks at t = 0 would both fail)
    expected = [i + 1 for i, t in enumerate(log.t[:-1]) if injected.fails(t)]
    assert len(expected) >= 2
    np.testing.assert_array_equal(_held_ticks(log), expected)
    assert log.diagnostic("num_failures")[-1] == len(expected)
    for i in expected:
        np.testing.assert_array_equal(log.u[i], log.u[i - 1])
    # Without the fault the same ticks change the torques: holding is the fault's doing.
    clean = simulate(load_scenario_string(_stand("")), progress=False).log
    assert clean.diagnostic("num_failures")[-1] == 0
    assert all(np.abs(clean.u[i] - clean.u[i - 1]).max() > 0 for i in expected)


def test_the_injected_failure_rate_is_the_share_of_ticks():
    injected = InjectedSolveFailures(5, 0.01, 0.001)
    share = np.mean([injected.fails(k * 0.001) for k in range(20000)])
    assert share == pytest.approx(0.01, abs=0.002)


@dataclasses.dataclass
class _Result:
    ok: bool
    status: str


@dataclasses.dataclass
class _OkFromResult:
    result: _Result

    @property
    def ok(self) -> bool:
        return self.result.ok


@dataclasses.dataclass
class _OkField:
    result: _Result
    ok: bool


@pytest.mark.parametrize("kind", [_OkFromResult, _OkField])
def test_a_failed_solution_fails_whichever_way_its_ok_is_read(kind):
    args = (_Result(True, "kSolutionFound"),) + ((True,) if kind is _OkField else ())
    solution = kind(*args)
    failed = failed_solution(solution)
    assert solution.ok and not failed.ok
    assert failed.result.status == INJECTED_FAILURE and not failed.result.ok


def _inertia(robot: RobotModel, name: str):
    body = robot.plant.GetBodyByName(name)
    return body.CalcSpatialInertiaInBodyFrame(robot.context)


def test_the_model_error_robot_differs_from_the_plant_by_the_requested_amounts():
    faults = Faults(torso_mass_error=0.1, com_offset_x=0.01, com_offset_z=-0.01)
    wrong, true = controller_robot(DEFAULT_MODEL, faults), RobotModel(DEFAULT_MODEL)
    bodies = ["torso"] + [
        f"{leg}_{link}" for leg in ("left", "right") for link in ("thigh", "shin", "foot")
    ]
    for name in bodies:
        a, b = _inertia(wrong, name), _inertia(true, name)
        np.testing.assert_allclose(a.get_com() - b.get_com(), [0.01, 0.0, -0.01], atol=1e-15)
        scale = 1.1 if name == "torso" else 1.0
        assert a.get_mass() == pytest.approx(scale * b.get_mass(), rel=1e-15)
        central = [M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3() for M in (a, b)]
        np.testing.assert_allclose(central[0], scale * central[1], rtol=1e-12, atol=1e-15)
    torso = true.plant.GetBodyByName("torso").get_mass(true.context)
    total = [r.plant.CalcTotalMass(r.context) for r in (wrong, true)]
    assert total[0] - total[1] == pytest.approx(0.1 * torso, rel=1e-12)
    assert controller_robot(DEFAULT_MODEL, Faults()) is None  # no error: the controller's own


def test_the_diagram_gives_the_controller_the_wrong_model_and_the_plant_the_true_one():
    scenario = load_scenario_string(_stand("torso_mass_error: -0.1"))
    built = build_diagram(scenario)
    controller = built.controller.robot
    plant_context = built.plant.CreateDefaultContext()
    torso_true = built.plant.GetBodyByName("torso").get_mass(plant_context)
    torso_controller = controller.plant.GetBodyByName("torso").get_mass(controller.context)
    assert torso_controller == pytest.approx(0.9 * torso_true, rel=1e-15)
    model = RobotModel(DEFAULT_MODEL)  # the model file's torso: the plant's is unchanged
    assert torso_true == model.plant.GetBodyByName("torso").get_mass(model.context)


def _sole_ground_friction(built) -> float:
    """The combined static friction of a sole point and the ground in the built plant."""
    scene_graph = built.diagram.GetSubsystemByName("scene_graph")
    inspector = scene_graph.model_inspector()
    mu = {}
    for geometry in inspector.GetAllGeometryIds():
        name = inspector.GetName(geometry)
        props = inspector.GetProximityProperties(geometry)
        if props is None or not (name == "ground" or name.endswith("heel")):
            continue
        mu["ground" if name == "ground" else "sole"] = props.GetProperty(
            "material", "coulomb_friction"
        ).static_friction()
    a, b = mu["ground"], mu["sole"]
    return 2 * a * b / (a + b)  # Drake's combination rule


def test_ground_friction_sets_the_simulated_sole_ground_friction():
    default = build_diagram(load_scenario_string(_stand("")))
    assert _sole_ground_friction(default) == pytest.approx(FRICTION)
    slippery = build_diagram(load_scenario_string(_stand("ground_friction: 0.5")))
    assert _sole_ground_friction(slippery) == pytest.approx(0.5, rel=1e-12)
    assert slippery.scenario.controller.qp.friction == default.scenario.controller.qp.friction


def test_the_sensor_fault_system_sits_between_plant_and_controller_only_when_needed():
    clean = build_diagram(load_scenario_string(_stand("")))
    assert not clean.diagram.HasSubsystemNamed("sensor_faults")
    faulty = build_diagram(load_scenario_string(_stand("delay_ticks: 1")))
    assert faulty.diagram.HasSubsystemNamed("sensor_faults")


def test_a_faulted_run_is_repeatable_bit_for_bit_and_the_seed_changes_it():
    faults = "velocity_noise: 0.05, nan_rate: 0.05, qp_failure_rate: 0.05, delay_ticks: 1"
    runs = [
        simulate(load_scenario_string(_stand(f"{faults}, seed: {seed}")), progress=False).log
        for seed in (4, 4, 5)
    ]
    for name in ("q", "v", "u", "diagnostics"):
        a, b, c = (getattr(r, name) for r in runs)
        if name == "diagnostics":  # without the wall-clock entries
            keep = [i for i, d in enumerate(DIAGNOSTICS) if d not in ("qp_solve_time", "tick_time")]
            a, b, c = a[:, keep], b[:, keep], c[:, keep]
        assert a.tobytes() == b.tobytes(), name
        assert a.tobytes() != c.tobytes(), name


@pytest.mark.parametrize(
    ("faults", "message"),
    [
        ("torso_mass_error: -1.5", "faults.torso_mass_error must be in (-1, 1]"),
        ("com_offset_x: 0.5", "faults.com_offset_x must be within 0.1 m"),
        ("velocity_noise: -0.1", "faults.velocity_noise must be in [0, 10] rad/s"),
        ("delay_ticks: 1000", "faults.delay_ticks must be in [0, 100]"),
        ("nan_times: [-1.0]", "faults.nan_times[0] must be >= 0 s"),
        ("nan_rate: 2", "faults.nan_rate must be in [0, 1]"),
        ("ground_friction: 0", "faults.ground_friction must be in (0, 2)"),
        ("qp_failure_rate: -0.01", "faults.qp_failure_rate must be in [0, 1]"),
        ("seed: -1", "faults.seed must be a non-negative integer"),
        ("delay: 1", "unknown key 'faults.delay'"),
    ],
)
def test_a_bad_fault_value_is_a_one_line_error(faults, message):
    with pytest.raises(ScenarioError) as error:
        load_scenario_string(_stand(faults), source="bad.yaml")
    text = str(error.value)
    assert "\n" not in text and text.startswith("bad.yaml: ") and message in text


def test_robot_indices_of_the_simulation_plant_match_the_controllers(robot):
    """The sensor-fault system is built from the simulation plant's indices; the controller
    reads its output in its own plant's layout: the same."""
    built = build_diagram(load_scenario_string(_stand("delay_ticks: 1")))
    assert robot_indices(built.plant) == robot.indices
