"""The comparison of runs: chattering measures worked out by hand, rows, tables, figures."""

import csv
import json

import numpy as np
import pytest

from drake_biped.analysis.compare import (
    OUTPUT_COLUMNS,
    ComparedRun,
    comparison_row,
    load_run,
    markdown_table,
    steady_samples,
    torque_chatter_rms,
    torque_rate_rms,
    write_tables,
)
from drake_biped.analysis.compare_figures import save_comparison_figures, zoom_window
from drake_biped.analysis.records import RunLog
from drake_biped.control.controller_io import DIAGNOSTICS
from drake_biped.pose import standing_pose
from drake_biped.tasks.zmp_tracking import ZMP_TRACKED as TRACKED

DT = 0.001  # [s]


def test_output_columns_cover_tracked():
    assert [name for name, _, _ in OUTPUT_COLUMNS] == list(TRACKED)


def test_torque_rate_rms_of_a_sine():
    t = np.arange(0.0, 2.0, 1e-4)
    a, w = 3.0, 2 * np.pi * 2.0  # 3 N m at 2 Hz
    u = np.column_stack([a * np.sin(w * t), np.zeros_like(t)])
    # RMS of a w cos(w t) over whole periods is a w / sqrt(2); the zero joint halves the mean.
    assert torque_rate_rms(t, u) == pytest.approx(a * w / np.sqrt(2) / np.sqrt(2), rel=1e-3)
    assert torque_rate_rms(t[:1], u[:1]) == 0.0
    assert torque_chatter_rms(t[:1], u[:1]) is None


def test_chatter_separates_oscillation_from_a_smooth_profile():
    t = np.arange(0.0, 1.0, DT)
    smooth = 10.0 * np.sin(2 * np.pi * 0.5 * t)  # a step's torque profile
    chatter = 0.5 * (-1.0) ** np.arange(len(t))  # +-0.5 N m every tick
    quiet = torque_chatter_rms(t, smooth[:, None])
    noisy = torque_chatter_rms(t, (smooth + chatter)[:, None])
    # A centred average of a smooth u leaves u'' var/2, var = h^2 half (half + 1) / 3 of the
    # 21-tick window: RMS 10 pi^2 var / (2 sqrt 2) ~ 1.3e-3 N m, against ~0.5 N m of chatter.
    var = DT**2 * 10 * 11 / 3
    assert quiet == pytest.approx(10 * np.pi**2 * var / (2 * np.sqrt(2)), rel=0.05)
    # The 21-tick average of +-0.5 alternating is +-0.5/21: the residual is 0.5 (1 - 1/21).
    assert noisy == pytest.approx(0.5 * (1 - 1 / 21), rel=2e-2)
    # du/dt counts both: the chatter's 1000 N m/s dominate the smooth 31 N m/s peak.
    assert torque_rate_rms(t, (smooth + chatter)[:, None]) > 900.0
    # Split by phase: chatter only in the second half.
    mixed = smooth + np.where(t >= 0.5, chatter, 0.0)
    first = t < 0.5
    assert torque_chatter_rms(t, mixed[:, None], where=first) < 0.05
    assert torque_chatter_rms(t, mixed[:, None], where=~first) == pytest.approx(noisy, rel=0.05)
    assert torque_chatter_rms(t, mixed[:, None], where=np.zeros(len(t), bool)) is None


def _log(robot, n: int = 400, modes=None) -> RunLog:
    q = standing_pose(robot.plant, 0.83, 0.0)
    t = DT * np.arange(n)
    diagnostics = np.zeros((n, len(DIAGNOSTICS)))
    diagnostics[:, DIAGNOSTICS.index("tick_time")] = 5e-4
    if modes is not None:
        diagnostics[:, DIAGNOSTICS.index("mode")] = modes
    k = len(TRACKED)
    tracking = np.zeros((n, 3 * k))
    tracking[:, 2 * k + 1] = 1.0  # com_z tracked
    tracking[:, 1] = 1e-3  # 1 mm above its target
    wrench = np.zeros((n, 2, 3))
    wrench[:, :, 1] = 140.0
    reference = np.column_stack([np.zeros(n), -0.1 * np.ones(n), 0.2 * np.ones(n)])
    return RunLog(
        t=t,
        q=np.tile(q, (n, 1)),
        v=np.zeros((n, robot.nv)),
        u=np.column_stack([np.sin(t)] * 6),
        foot_wrench=wrench,
        diagnostics=diagnostics,
        other_contacts=np.zeros(n),
        q_names=list(robot.plant.GetPositionNames(add_model_instance_prefix=False)),
        v_names=list(robot.plant.GetVelocityNames(add_model_instance_prefix=False)),
        u_names=list(robot.plant.GetActuatorNames(add_model_instance_prefix=False)),
        model_file="package://drake_biped/amber3.urdf",
        tracked=TRACKED,
        extra={"output_tracking": tracking, "zmp_reference": reference},
    )


SUMMARY = {
    "scenario": "unified_qp",
    "fell": False,
    "sim_time_s": 0.4,
    "qp_failures": 0,
    "tick_median_us": 700.0,
    "tick_p99_us": 900.0,
    "qp_solve_median_us": 400.0,
    "real_time_factor": 0.8,
    "metrics": {
        "steps_completed": 3,
        "steps_scheduled": 3,
        "distance_walked_m": 0.2,
        "zmp_excursion_max_m": 0.0,
        "stance_slip_max_m": 5e-6,
        "output_rms": {"com_z": 1e-3},
    },
}


def test_run_folder_round_trip_and_row(robot, tmp_path):
    log = _log(robot)
    log.save(tmp_path / "log.npz")
    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY))
    run = load_run(tmp_path, "unified QP")
    np.testing.assert_array_equal(run.log.u, log.u)
    np.testing.assert_array_equal(run.log.extra["zmp_reference"], log.extra["zmp_reference"])
    assert run.log.u_names == log.u_names
    row = comparison_row(run)
    assert row["controller"] == "unified QP" and row["steps"] == "3/3"
    assert row["rms_com_z_mm"] == pytest.approx(1.0)
    assert row["rms_com_x_mm"] is None  # not tracked by the unified QP
    assert row["stance_slip_max_um"] == pytest.approx(5.0)
    assert row["torque_rate_rms_Nm_per_s"] == pytest.approx(torque_rate_rms(log.t[1:], log.u[1:]))
    assert row["tick_median_us"] == 700.0
    assert row["torque_chatter_ss_Nm"] is None  # the synthetic log never leaves mode 0
    assert row["torque_chatter_ds_Nm"] == pytest.approx(row["torque_chatter_rms_Nm"])


def test_missing_run_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="summary.json not found"):
        load_run(tmp_path, "nothing")


def test_tables(tmp_path):
    rows = [
        {"controller": "a", "fell": False, "distance_m": 1.0, "rms_com_x_mm": None},
        {"controller": "b", "fell": True, "distance_m": 0.123456, "rms_com_x_mm": 2.0},
    ]
    md = markdown_table(rows)
    assert md.splitlines()[0] == "| | a | b |"
    assert "| fell | no | yes |" in md
    assert "| distance_m | 1 | 0.1235 |" in md
    assert "| rms_com_x_mm | - | 2 |" in md
    md_path, csv_path = write_tables(rows, tmp_path)
    assert md_path.read_text() == md
    with csv_path.open() as f:
        read = list(csv.DictReader(f))
    assert [r["controller"] for r in read] == ["a", "b"]
    assert read[0]["rms_com_x_mm"] == ""


def test_figures_and_zoom(robot, tmp_path):
    modes = np.zeros(400)
    modes[250:] = 1  # a lift-off at t = 0.25 s
    runs = [ComparedRun(label, tmp_path, SUMMARY, _log(robot, modes=modes)) for label in ("a", "b")]
    t0, t1 = zoom_window(runs[0], length=0.1)
    assert (t0, t1) == pytest.approx((0.25 - 0.04, 0.25 + 0.06))
    paths = save_comparison_figures(runs, robot.plant, tmp_path, torque_limit=30.0)
    assert len(paths) == 5 and all(p.is_file() for p in paths)


def test_steady_samples_leave_out_windows_across_a_switch():
    t = DT * np.arange(100)
    mode = np.where(t < 0.05, 0.0, 1.0)  # a lift-off at sample 50
    steady = steady_samples(t, mode, window=0.01)  # half = 5 samples
    # Sample k's window is k - 5 .. k + 5: the change (between 49 and 50) is in it for 45 .. 54.
    assert not steady[45:55].any()
    assert steady[:45].all() and steady[55:].all()
    assert steady_samples(t, np.zeros(100)).all()


def test_torque_measures_of_a_fall_stop_at_the_first_failed_tick(robot, tmp_path):
    log = _log(robot)
    log.diagnostics[300:, DIAGNOSTICS.index("num_failures")] = 1.0 + np.arange(100)
    log.u[300:] = 25.0 * (-1.0) ** np.arange(100)[:, None]  # what a held, falling run might do
    log.save(tmp_path / "log.npz")
    (tmp_path / "summary.json").write_text(json.dumps({**SUMMARY, "qp_failures": 100}))
    kept = comparison_row(load_run(tmp_path, "failing"))  # walked on: every tick counts
    assert kept["peak_torque_Nm"] == pytest.approx(25.0)
    (tmp_path / "summary.json").write_text(
        json.dumps({**SUMMARY, "qp_failures": 100, "fell": True})
    )
    row = comparison_row(load_run(tmp_path, "failing"))
    assert row["first_qp_failure_s"] == pytest.approx(log.t[300])
    assert row["torque_rate_rms_Nm_per_s"] == pytest.approx(
        torque_rate_rms(log.t[1:300], log.u[1:300])
    )
    assert row["peak_torque_Nm"] < 1.0
