"""The committed PHZD gaits (eqs. 51-52): constraints and PHZD residual recomputed from the
files, periodicity through the impact, inverse dynamics against Drake's, model checks, and the
infeasibility report."""

import dataclasses

import numpy as np
import pytest
from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff
from pydrake.multibody.tree import MultibodyForces

from drake_biped.human_inspired.autodiff import with_gradients
from drake_biped.human_inspired.cwf import cwf
from drake_biped.human_inspired.gait_file import (
    GAITS_DIR,
    GaitFileError,
    GaitModelError,
    load_gait,
    save_gait,
)
from drake_biped.human_inspired.human_data import load_human_fit
from drake_biped.human_inspired.phzd import (
    NUM_ALPHA,
    PhzdProblem,
    design_of,
    optimize,
    optimize_staged,
)

MODELS = {
    "amber3_human": "package://drake_biped/amber3_human.urdf",
    "amber3": "package://drake_biped/amber3.urdf",
}
TOLERANCE = 1e-6  # the issue's: every constraint to 1e-6


@pytest.fixture(scope="module", params=sorted(MODELS))
def committed(request):
    model = MODELS[request.param]
    gait = load_gait(GAITS_DIR / f"{request.param}.yaml", model)
    human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
    return gait, PhzdProblem(model, human, gait.design)


def test_committed_gait_satisfies_every_constraint(committed):
    gait, problem = committed
    z = design_of(gait).pack()
    problem.min_hip_velocity_ratio = gait.design.min_hip_velocity_ratio[-1]
    residuals = problem.residuals(z)
    assert residuals.max() <= TOLERANCE, problem.violated(z, TOLERANCE)
    assert residuals.max() == pytest.approx(gait.max_constraint_residual, rel=1e-6, abs=1e-12)
    assert problem.phzd_residual(z) == pytest.approx(gait.phzd_residual, rel=1e-6, abs=1e-12)
    assert problem.phzd_residual(z) <= TOLERANCE
    assert problem.cost(z) == pytest.approx(gait.cost, rel=1e-9)
    impact = problem.impact(design_of(gait))
    assert impact.step_length == pytest.approx(gait.step_length, rel=1e-9)
    assert impact.hip_velocity_ratio >= gait.design.min_hip_velocity_ratio[-1] - TOLERANCE


def test_committed_gait_is_periodic_through_the_impact(committed):
    """x+ (after the impact and relabelling) is the surface state at tau = 0 with the hip
    velocity the impact leaves: the PHZD conditions seen from the states."""
    gait, problem = committed
    design = design_of(gait)
    impact = problem.impact(design)
    nq = problem.robot.indices.nq
    start = problem.outputs.surface_state(
        0.0,
        impact.hip_velocity_ratio * gait.v_hip,
        gait.stance,
        gait.params,
        stance_sole_x=impact.step_length,
    )
    np.testing.assert_allclose(impact.post[:nq], start.q, atol=1e-5)
    np.testing.assert_allclose(impact.post[nq:], start.v, atol=1e-5)
    # The impact stops the landing sole and its impulse pushes up.
    assert impact.impulse[1] > 0


def test_step_profile_torques_match_drakes_inverse_dynamics(committed):
    gait, problem = committed
    plant, robot = problem.robot.plant, problem.robot
    context = plant.CreateDefaultContext()
    profile = problem.step_profile(design_of(gait), samples=7)
    for q, v, u, wrench in zip(profile.q, profile.v, profile.u, profile.wrench, strict=True):
        x = np.concatenate([q, v])
        plant.SetPositionsAndVelocities(context, x)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(context, forces)  # gravity (DRAKE_NOTES)
        J = robot.evaluate(x).soles[gait.stance].J
        forces.mutable_generalized_forces()[:] += J.T @ wrench
        vdot = _vdot_at(problem, gait, q)
        id_tau = plant.CalcInverseDynamics(context, vdot, forces)
        np.testing.assert_allclose(id_tau, robot.B @ u, atol=1e-6)
    # A human-like step: the stance foot carries about the body weight, torques within limits.
    assert np.all(profile.wrench[:, 1] > 0.5 * problem.weight)
    assert np.all(np.abs(profile.u) <= problem.geometry.torque_limit + 1e-6)


def _vdot_at(problem, gait, q):
    """The surface accelerations at the phase of q (p_hip_ddot = 0)."""
    tau = gait.params.tau(float(problem.outputs.hip_row(gait.stance) @ q))
    return problem.outputs.surface_state(tau, gait.v_hip, gait.stance, gait.params).vdot


@pytest.mark.parametrize("where", ["committed", "cold_start"])
def test_exact_gradients_match_central_differences(committed, where):
    """The solvers' gradients (AutoDiffXd through the plant) against central differences of
    the float evaluation, at the gait and at the human fit the cold start begins from."""
    gait, problem = committed
    z = design_of(gait).pack() if where == "committed" else problem.initial_guess().pack()
    for f in (problem.constraint_values, problem.cost):
        exact = with_gradients(f)(InitializeAutoDiff(z).ravel())
        J = ExtractGradient(np.atleast_1d(exact))
        np.testing.assert_allclose([x.value() for x in np.atleast_1d(exact)], f(z), atol=1e-12)
        central = np.empty_like(J)
        for i in range(z.size):
            step = np.zeros(z.size)
            step[i] = 1e-6 * max(1.0, abs(z[i]))
            central[:, i] = (np.atleast_1d(f(z + step)) - np.atleast_1d(f(z - step))) / (
                2 * step[i]
            )
        # Central differences are good to ~1e-9 of the largest entry here (measured).
        np.testing.assert_allclose(J, central, atol=1e-7 * max(1.0, np.abs(J).max()))


def test_loading_a_gait_for_another_model_is_an_error(tmp_path):
    with pytest.raises(GaitModelError, match="optimized for"):
        load_gait(GAITS_DIR / "amber3_human.yaml", MODELS["amber3"])
    gait = load_gait(GAITS_DIR / "amber3.yaml")
    changed = dataclasses.replace(gait, model_fingerprint={**gait.model_fingerprint, "mass": 1.0})
    save_gait(changed, tmp_path / "changed.yaml")
    with pytest.raises(GaitModelError, match="changed since"):
        load_gait(tmp_path / "changed.yaml", MODELS["amber3"])


def test_infeasible_design_reports_the_violated_constraints():
    gait = load_gait(GAITS_DIR / "amber3.yaml", MODELS["amber3"])
    human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
    # A 1.5 m step is out of the legs' reach: the guard's step-length row must be named.
    config = dataclasses.replace(
        gait.design, min_step_length=1.5, path_samples=5, major_iterations=30
    )
    problem = PhzdProblem(MODELS["amber3"], human, config)
    result = optimize(problem, design_of(gait), feasibility_only=True)
    assert not result.success
    names = [name for name, _ in result.violated]
    assert names and all(amount > config.feasibility_tolerance for _, amount in result.violated)
    assert "guard_step_length" in names


@pytest.mark.slow
def test_rerunning_the_optimization_reproduces_the_committed_gait():
    """From the cold start, every stage feasible to 1e-6 and the same local optimum.

    The gait (its desired outputs over the step, v_hip, T, p_hip^+) must match to 1e-6 and
    the cost to 1e-9. The CWF parameters get 1e-5: the torso's alpha2 is weakly determined
    (its oscillation is 0.014 rad, decaying as exp(-5 t)); the 3.13 environment's re-run
    moved it by 2.9e-6 while the outputs moved 1.3e-7 rad (README). Other optima the
    measurements reached (the staged design's) differ from this one by more than 1 in some
    parameter."""
    gait = load_gait(GAITS_DIR / "amber3.yaml", MODELS["amber3"])
    human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
    results = optimize_staged(PhzdProblem(MODELS["amber3"], human, gait.design))
    assert len(results) == 1 + len(gait.design.min_hip_velocity_ratio)
    assert all(r.success and r.max_residual <= TOLERANCE for r in results)
    got, want = results[-1].design, design_of(gait)
    np.testing.assert_allclose(got.pack()[NUM_ALPHA:], want.pack()[NUM_ALPHA:], atol=1e-6)
    s = np.linspace(0.0, 1.0, 201)[:, None]
    np.testing.assert_allclose(
        cwf(got.alpha, got.step_time * s), cwf(want.alpha, want.step_time * s), atol=1e-6
    )
    np.testing.assert_allclose(got.alpha, want.alpha, atol=1e-5)
    assert results[-1].cost == pytest.approx(gait.cost, rel=1e-9)


def test_malformed_gait_files_and_designs_are_clear_errors(tmp_path):
    gait = load_gait(GAITS_DIR / "amber3.yaml")
    save_gait(dataclasses.replace(gait, alpha=gait.alpha[:4]), tmp_path / "short.yaml")
    with pytest.raises(GaitFileError, match="alpha of shape"):
        load_gait(tmp_path / "short.yaml")
    with pytest.raises(GaitFileError, match="not found"):
        load_gait(tmp_path / "missing.yaml")
    human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
    bad = dataclasses.replace(gait.design, solver="quadprog", min_hip_velocity_ratio=[])
    with pytest.raises(ValueError, match="solver 'quadprog'.*at least one stage"):
        PhzdProblem(MODELS["amber3"], human, bad)


@pytest.mark.parametrize("ratio, rate", [(1.0, 0.0), (0.6, 1.5), (0.85, -0.5)])
def test_recovery_inverse_dynamics_is_the_surface_at_another_hip_velocity(ratio, rate):
    """The recovery rows' shortcut (velocities scaled by ratio, vdot = ratio^2 vdot + rate v,
    Coriolis by ratio^2) against the surface state made at that hip velocity and
    acceleration, through Drake's inverse dynamics."""
    gait = load_gait(GAITS_DIR / "amber3.yaml", MODELS["amber3"])
    human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
    problem = PhzdProblem(MODELS["amber3"], human, gait.design)
    plant, robot = problem.robot.plant, problem.robot
    context = plant.CreateDefaultContext()
    design = design_of(gait)
    for sample in problem._samples(design, np.array([0.0, 0.3, gait.step_time])):
        u, wrench = problem.recovery_inverse_dynamics(sample, ratio, rate)
        tau = gait.params.tau(float(problem.outputs.hip_row(gait.stance) @ sample.q))
        state = problem.outputs.surface_state(
            tau, ratio * gait.v_hip, gait.stance, gait.params, p_hip_ddot=rate * gait.v_hip
        )
        np.testing.assert_allclose(state.q, sample.q, atol=1e-12)
        x = np.concatenate([state.q, state.v])
        plant.SetPositionsAndVelocities(context, x)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(context, forces)
        forces.mutable_generalized_forces()[:] += robot.evaluate(x).soles[gait.stance].J.T @ wrench
        id_tau = plant.CalcInverseDynamics(context, state.vdot, forces)
        np.testing.assert_allclose(id_tau, robot.B @ u, atol=1e-6)


def test_sole_limited_zero_dynamics_keep_set_a_near_its_speed():
    """Set A's design asks the step to let the hip win back what the impact takes with the CoP
    inside the sole (recovery rows): its zero dynamics, driven back to v_hip within the sole's
    CoP bounds, stay within 5 % of v_hip; the first gait, without those rows, lost 27 % there
    and 27.8 % in the contact simulation (README)."""
    for name, within in (("amber3.yaml", True), ("studies/amber3_no_recovery.yaml", False)):
        gait = load_gait(GAITS_DIR / name, MODELS["amber3"])
        human = load_human_fit(GAITS_DIR.parents[1] / gait.human_fit)
        problem = PhzdProblem(MODELS["amber3"], human, gait.design)
        walk = problem.sole_limited_walk(design_of(gait), zmp_margin=0.01)
        assert (abs(walk.speed_error) <= 0.05) == within, (name, walk)
        assert walk.step_time >= gait.step_time - 0.002  # the impact only slows the hip
    assert gait.design.recovery_rate == 0.0 and walk.lowest_ratio < 0.5
