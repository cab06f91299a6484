"""The unified QP re-planned on the MPC's sample grid (UnifiedQp on_grid, task.mpc_on_grid):
the first sample tau long, to the next grid point; on a grid point the QP is the old one."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from drake_biped.control.clf_qp import ClfProblem, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.unified_qp import UnifiedQp, _Horizon
from drake_biped.planning.gait import GaitConfig, GaitSchedule
from drake_biped.planning.lipm import discrete_lipm
from drake_biped.planning.lipm_mpc_problem import (
    MpcConfig,
    MpcStructure,
    build_mpc_problem,
    grid_first_sample,
)

H = 0.001  # control period [s]
FIELDS = ("H", "f", "A_ineq", "lb", "ub", "A_eq", "b_eq", "zmp_lo", "zmp_hi", "times")


def _close(a, b, err_msg="", tol=1e-12):
    """a == b to tol relative to b's largest finite entry."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.max(np.abs(b[np.isfinite(b)]), initial=1.0)
    np.testing.assert_allclose(a, b, rtol=tol, atol=tol * scale, err_msg=err_msg)


# Off the grid the references are computed another way (P A(tau) against the samples' maps,
# np.linalg.inv(B_z(tau)) against T(tau)): they agree to rounding amplified by A^{N-1}'s
# ~1e5 entries (the unstable mode over 2.9 s), which zeta's rows cancel, and by 1 / tau.
OFF_GRID = 1e-10


def test_grid_first_sample():
    assert grid_first_sample(0.3, 0.1) == 0.1  # 0.3 / 0.1 is 2.9999999999999996
    assert grid_first_sample(0.7000000000000001, 0.1) == 0.1
    assert grid_first_sample(0.737, 0.1) == pytest.approx(0.063, abs=1e-12)
    assert grid_first_sample(0.799, 0.1) == pytest.approx(0.001, abs=1e-12)
    assert grid_first_sample(0.7996, 0.1, min_first=0.0003) == pytest.approx(0.0004, abs=1e-12)
    assert grid_first_sample(0.7996, 0.1, min_first=0.001) == pytest.approx(0.1004, abs=1e-12)


@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
@pytest.mark.parametrize("cost", ["eq36", "source"])
def test_on_a_grid_point_the_problem_is_the_old_one(four_steps, cost, terminal):
    s = MpcStructure(MpcConfig(com_height=0.6, cost=cost, terminal_constraints=terminal))
    x0 = np.array([0.01, 0.1, -0.005])
    for t in (0.3, 1.0, 2.7, 5.9):
        old, new = (
            build_mpc_problem(s, four_steps, t, x0),
            build_mpc_problem(s, four_steps, t, x0, 0.1),
        )
        for name in FIELDS:
            _close(getattr(new, name), getattr(old, name), err_msg=f"{name} at t = {t}")


@pytest.mark.parametrize("discretization", ["exact", "euler"])
def test_the_first_sample_maps_are_the_samples_chained(discretization):
    """MpcStructure.first_sample's P A(tau), P B(tau) against x_{k+1} = A_k x_k + B_k u_k
    chained sample by sample (A_0 = A(tau), the others A(dT); as the study's aligned_plan)."""
    cfg = MpcConfig(com_height=0.6, discretization=discretization)
    s, n, tau = MpcStructure(cfg), cfg.horizon_steps, 0.037
    A_bar, B_bar, discount = s.first_sample(tau)
    steps = [discrete_lipm(cfg.omega, tau, discretization)]
    steps += [discrete_lipm(cfg.omega, cfg.dt, discretization)] * (n - 1)
    A_k, B_k = np.eye(3), np.zeros((3, n))
    for k, (A, B) in enumerate(steps):
        A_k, B_k = A @ A_k, A @ B_k
        B_k[:, k] += B
        _close(A_bar[3 * k : 3 * k + 3], A_k)
        _close(B_bar[3 * k : 3 * k + 3], B_k)
    lam = (lambda A: A[0, 0] + A[0, 1] * cfg.omega)(steps[1][0])
    lam_tau = steps[0][0][0, 0] + steps[0][0][0, 1] * cfg.omega
    assert discount == pytest.approx(1.0 / (lam ** (n - 1) * lam_tau), rel=1e-12)
    if discretization == "exact":  # the true horizon's e^{-omega (t_N - t)}
        assert discount == pytest.approx(math.exp(-cfg.omega * ((n - 1) * cfg.dt + tau)), 1e-12)


@pytest.mark.parametrize("min_first", [0.5 * H, 0.05])
def test_the_grid_bounds_are_build_mpc_problems_at_every_tick(min_first):
    """_Horizon.grid_bounds at every tick of a walk whose phases do not start on the grid
    (0.55 s single supports, 0.25 s double supports): the first sample's window from t on."""
    gait = GaitConfig(t_ss=0.55, t_ds=0.25, initial_ds=0.33, num_steps=3)
    schedule = GaitSchedule(gait, -0.02, 0.02)
    structure = MpcStructure(MpcConfig(com_height=0.6))
    horizon, differed = _Horizon(structure, schedule), 0
    for k in range(int((schedule.phases[-1].t_start + 0.5) / H)):
        t = k * H
        tau = grid_first_sample(t, 0.1, min_first)
        t_ref = t if tau == 0.1 else t + (tau - 0.1)  # t_g, written out (the oracle's)
        lo, hi = horizon.grid_bounds(t, t_ref, tau != 0.1)
        want = build_mpc_problem(structure, schedule, t, np.zeros(3), tau)
        np.testing.assert_array_equal(lo, want.zmp_lo, err_msg=f"t = {t}")
        np.testing.assert_array_equal(hi, want.zmp_hi, err_msg=f"t = {t}")
        old = build_mpc_problem(structure, schedule, t_ref, np.zeros(3))
        differed += not np.array_equal(lo, old.zmp_lo) or not np.array_equal(hi, old.zmp_hi)
    assert differed > 0  # the first sample's own window mattered on some ticks


def _problem(robot, snap, stance):
    builder = OutputBuilder(robot, snap).com_z((snap.com[1], 0.0, 0.0))
    builder.torso_pitch((0.0, 0.0, 0.0))
    if stance != BOTH:
        builder.sole("right", snap.soles["right"].pose, np.zeros(3), np.zeros(3))
    return ClfProblem(stance, builder.build())


def _qp(robot, schedule, snap, terminal, on_grid, discretization="exact", **options):
    mpc = MpcConfig(
        com_height=float(snap.com[1]),
        terminal_constraints=terminal,
        discretization=discretization,
    )
    clf = ClfQpConfig(zmp_back=-0.035, zmp_front=0.135, torque_limit=30.0)
    return UnifiedQp(clf, robot.B, mpc, schedule, H, on_grid=on_grid, **options)


CASES = [(BOTH, 0.5), (("left",), 2.0), (("left",), 2.4)]  # grid points


@pytest.mark.parametrize("penalty", [None, 1000.0], ids=["hard", "priced"])
@pytest.mark.parametrize("terminal", [False, True], ids=["r=0", "terminal"])
def test_on_the_grid_the_unified_qp_is_the_old_one(robot, standing, terminal, penalty):
    """On a grid point the option's QP data equal the old QP's (1e-12), after off-grid ticks
    rewrote its maps; a tick later they differ."""
    snap, schedule = standing
    old = _qp(robot, schedule, snap, terminal, False, capture_penalty=penalty)
    new = _qp(robot, schedule, snap, terminal, True, capture_penalty=penalty)
    zmp_state = float(snap.com[0]) + 0.01
    for stance, t in CASES:
        problem = _problem(robot, snap, stance)
        new.assemble(snap, problem, t - 0.037, zmp_state)  # off the grid first
        a = old.assemble(snap, problem, t, zmp_state)
        b = new.assemble(snap, problem, t, zmp_state)
        assert b.first_duration == 0.1
        for name in ("H", "f", "A", "lb", "ub", "A_eq", "b_eq"):  # bit for bit
            np.testing.assert_array_equal(getattr(b, name), getattr(a, name), f"{name}, t = {t}")
        np.testing.assert_array_equal(new._T_split, old._T_inv)
        a = old.assemble(snap, problem, t + H, zmp_state)
        b = new.assemble(snap, problem, t + H, zmp_state)
        assert b.first_duration == pytest.approx(0.1 - H, abs=1e-12)
        assert not np.allclose(b.A_eq, a.A_eq)


@pytest.mark.parametrize(
    "terminal, min_first, discretization",
    [(False, None, "exact"), (True, None, "exact"), (False, 0.05, "exact"), (True, 0.05, "euler")],
)
def test_off_the_grid_the_unified_qp_is_build_mpc_problems_on_the_grid(
    robot, standing, terminal, min_first, discretization
):
    """Off a grid point the MPC block is build_mpc_problem(first_duration=tau)'s in the
    solver's coordinates y = B_z(tau) U (T = B_z(tau)^-1), its lifted COM goal and the
    synthesis row's lead T[0], and a solution's U = T y."""
    snap, schedule = standing
    qp = _qp(robot, schedule, snap, terminal, True, discretization, grid_min_first=min_first)
    cfg, y, nu = qp.mpc_config, qp.layout["y"], qp.nu
    zmp_state = float(snap.com[0]) + 0.01
    for stance, t in CASES:
        for dt in (-0.001, -0.037, -0.063, -0.099):
            blocks = qp.assemble(snap, _problem(robot, snap, stance), t + dt, zmp_state)
            tau = blocks.first_duration  # half-dT: 0.101 and 0.137, merged with the next
            merged = min_first is not None and -dt < min_first
            assert tau == pytest.approx(-dt + (0.1 if merged else 0.0), abs=1e-12)
            mpc = build_mpc_problem(qp.structure, schedule, t + dt, blocks.x0, tau)
            T = np.linalg.inv(mpc.A_ineq)
            _close(qp._T_split, T, tol=OFF_GRID)
            m, k = len(blocks.clf.lb), qp.structure.num_eq
            _close(blocks.lb[m : m + qp.N], mpc.lb, tol=OFF_GRID)
            _close(blocks.ub[m : m + qp.N], mpc.ub, tol=OFF_GRID)
            _close(blocks.f[y], T.T @ mpc.f, tol=OFF_GRID)
            _close(blocks.A_eq[:k, y], mpc.A_eq @ T, tol=OFF_GRID)
            _close(blocks.b_eq[:k], mpc.b_eq, tol=OFF_GRID)
            zeta_y = (mpc.A_eq[1] if terminal else _zeta_row(qp, tau)) @ T
            g = qp.layout.index("g")
            _close(blocks.A_eq[k, y], zeta_y, tol=OFF_GRID)
            assert blocks.A_eq[k, g] == -1.0
            goal = 2.0 * cfg.w_goal * np.outer(zeta_y, zeta_y)
            _close(blocks.H[y, y], T.T @ mpc.H @ T - goal, tol=OFF_GRID)
            _close(blocks.A_eq[-1, y], qp.zmp_lead * T[0], tol=OFF_GRID)
            assert blocks.A_eq[-1, :nu] @ np.ones(nu) != 0.0  # the synthesis' torque columns


def _zeta_row(qp, tau):
    _, B_bar, _ = qp.structure.first_sample(tau)
    return np.array([1.0, -1.0 / qp.mpc_config.omega, 0.0]) @ B_bar[-3:]


def test_a_solution_on_the_grid_is_split_by_its_own_map(robot, standing):
    snap, schedule = standing
    qp = _qp(robot, schedule, snap, False, True)
    problem = _problem(robot, snap, BOTH)
    t = 0.5 - 0.037
    sol = qp.solve(snap, problem, t, float(snap.com[0]))
    assert sol.ok and sol.first_duration == pytest.approx(0.037, abs=1e-12)
    y = sol.result.x[qp.layout["y"]]
    mpc = sol.mpc  # build_mpc_problem on the grid, tau of the tick
    zmp = mpc.A_ineq @ sol.U  # the predicted ZMP less its free response
    np.testing.assert_allclose(zmp, y, atol=1e-12)
    assert np.all(zmp >= mpc.lb - 1e-6) and np.all(zmp <= mpc.ub + 1e-6)
    assert abs(mpc.dcm_residual(sol.U)) < 1e-6


def test_the_option_needs_the_lifted_eq36_block(robot, standing):
    snap, schedule = standing
    clf = ClfQpConfig(zmp_back=-0.035, zmp_front=0.135, torque_limit=30.0)
    mpc = MpcConfig(com_height=float(snap.com[1]), cost="source")
    with pytest.raises(ValueError, match="eq36"):
        UnifiedQp(clf, robot.B, mpc, schedule, H, on_grid=True)


def test_the_scenario_option(robot):
    from drake_biped.diagram import build_diagram
    from drake_biped.scenario import load_scenario

    root = Path(__file__).resolve().parents[1]
    study = load_scenario(root / "diagrams" / "studies" / "unified_qp_grid.yaml")
    base = load_scenario(root / "diagrams" / "unified_qp.yaml")
    assert study.task.mpc_on_grid and not base.task.mpc_on_grid
    assert dataclasses.replace(study.task, mpc_on_grid=False) == base.task
    assert build_diagram(study).controller.task.qp.grid_min_first == 0.5 * H  # half a tick
    half = load_scenario(root / "diagrams" / "studies" / "unified_qp_grid_half_dt.yaml")
    assert dataclasses.replace(half.task, mpc_grid_min_first=None) == study.task
    qp = build_diagram(half).controller.task.qp
    assert qp.on_grid and qp.grid_min_first == 0.05


@pytest.mark.slow  # a fresh interpreter (test_warm_up.py's first ticks)
def test_the_grid_kernel_is_warmed_up_with_the_controller():
    """The option's kernel (compiled_unified.grid_maps, every off-grid tick) compiles or loads
    when the controller is built, not in its first ticks (the first 20 are off the grid)."""
    import json
    import subprocess
    import sys

    from test_warm_up import _FIRST_TICKS, REPO

    code = _FIRST_TICKS % ([("studies/unified_qp_grid", "daqp")],)
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr[-3000:]
    seen = json.loads(run.stdout.strip().splitlines()[-1])["studies/unified_qp_grid daqp"]
    assert seen["compiled"] == [] and seen["new overloads"] == [], seen


@pytest.mark.slow  # two pushed 4-step walks, one of them to its end (20 s simulated)
def test_a_pushed_walk_the_old_qp_fails_survives_on_the_grid():
    """diagrams/studies/unified_infeasibility.py --walks: +5 N s at 1.4 s with 60 N m joints
    (uni_f5_tau60) fells the unified QP with its MPC block re-planned off the grid, its QP
    failing; re-planned on the grid (half-tick first samples) it walks its 5 steps, no failure."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "diagrams" / "studies"))
    import unified_infeasibility as study

    old = study.walk_row("uni_f5_tau60", None, grid=False)
    assert not old["survived"] and old["qp_failures"] > 0
    new = study.walk_row("uni_f5_tau60", None, grid=True)
    assert new["survived"] and new["steps"] == "5/5" and new["qp_failures"] == 0


@pytest.mark.parametrize(
    "edit, message",
    [
        ({"mpc_grid_min_first": 0.02}, "task.mpc_grid_min_first .* needs task.mpc_on_grid"),
        (
            {"mpc_on_grid": True, "mpc_grid_min_first": 0.1},
            r"task.mpc_grid_min_first must be in \[0, task.mpc.dt\) = \[0, 0.1\)",
        ),
        ({"mpc_on_grid": True, "mpc": {"cost": "source"}}, "task.mpc_on_grid needs task.mpc.cost"),
    ],
)
def test_the_grid_options_are_checked_at_load_naming_the_scenario_fields(tmp_path, edit, message):
    """A scenario's grid options fail when it loads (not at build), in its own field names."""
    import yaml

    from drake_biped.scenario import ScenarioError, load_scenario

    root = Path(__file__).resolve().parents[1]
    text = (root / "diagrams" / "unified_qp.yaml").read_text()
    data = yaml.safe_load(text.replace("!UnifiedZmpWalking", ""))  # the tag: put back below
    task = data["task"]
    for key, value in edit.items():
        if isinstance(value, dict):
            task.setdefault(key, {}).update(value)
        else:
            task[key] = value
    path = tmp_path / "unified_bad.yaml"
    dumped = yaml.safe_dump(data, sort_keys=False).replace("task:\n", "task: !UnifiedZmpWalking\n")
    path.write_text(dumped)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)
