"""Figures of merit of a run, computed from its log: what the plant did, not what the controller
believed (contact wrenches from the plant's ContactResults, kinematics from the logged state)."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_biped.analysis.records import LogKinematics, RunLog
from drake_biped.control.contact_mode import ContactSwitchConfig
from drake_biped.model_params import LEGS
from drake_biped.planning.gait import GaitSchedule

# A sole carries weight above this normal force [N]: the controllers' default contact threshold
# (a walking scenario's own, task.switching.contact_force, is passed in).
CONTACT_FORCE = ContactSwitchConfig().contact_force
LANDING_TOLERANCE = 0.02  # a step counts when its sole lands within this of its target x [m]


@dataclasses.dataclass(frozen=True)
class SupportGeometry:
    heel: float  # the sole's contact reach behind the sole point [m]
    toe: float  # ... and in front of it [m]


def standing_metrics(com: np.ndarray) -> dict:
    drift = np.linalg.norm(com - com[0], axis=1)
    return {
        "com_drift_max_m": float(drift.max()),
        "com_drift_final_m": float(drift[-1]),
        "com_initial_m": com[0].tolist(),
        "com_final_m": com[-1].tolist(),
    }


def measured_zmp(
    log: RunLog, soles: np.ndarray, contact_force: float = CONTACT_FORCE
) -> tuple[np.ndarray, np.ndarray]:
    """(zmp, in_contact): the ZMP of the total ground reaction, eq. (21) summed over the feet,
    x_z = sum(x_i Fz_i - My_i) / sum(Fz_i), NaN when the robot carries less than
    `contact_force` [N]; and per foot whether it carries weight, (T, 2)."""
    fz = log.foot_wrench[:, :, 1]
    my = log.foot_wrench[:, :, 2]
    in_contact = fz > contact_force
    total = fz.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        zmp = (soles[:, :, 0] * fz - my).sum(axis=1) / total
    zmp[total < contact_force] = np.nan
    return zmp, in_contact


def support_polygon(
    soles: np.ndarray, in_contact: np.ndarray, geometry: SupportGeometry
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of the feet that carry weight: from the rearmost heel to the foremost toe."""
    x = soles[:, :, 0]
    lo = np.where(in_contact, x - geometry.heel, np.inf).min(axis=1)
    hi = np.where(in_contact, x + geometry.toe, -np.inf).max(axis=1)
    return lo, hi


def _contact_segments(flags: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate([[0], flags.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def stance_slip(soles: np.ndarray, in_contact: np.ndarray) -> tuple[float, float]:
    """(largest slip [m], largest |pitch| [rad]) of any sole over any stretch it carried weight."""
    slip, pitch = 0.0, 0.0
    for i in range(len(LEGS)):
        for a, b in _contact_segments(in_contact[:, i]):
            x = soles[a:b, i, 0]
            slip = max(slip, float(x.max() - x.min()))
            pitch = max(pitch, float(np.abs(soles[a:b, i, 2]).max()))
    return slip, pitch


def steps_completed(log: RunLog, soles: np.ndarray, in_contact, schedule: GaitSchedule) -> int:
    """Footsteps whose sole landed (carries weight) within LANDING_TOLERANCE of its target."""
    count = 0
    for step in schedule.footsteps:
        i = LEGS.index(step.foot)
        after = log.t >= step.t_touchdown
        landed = after & in_contact[:, i] & (np.abs(soles[:, i, 0] - step.x) < LANDING_TOLERANCE)
        window = after & (log.t <= step.t_touchdown + schedule.config.t_ds)
        if np.any(landed & window):
            count += 1
        else:
            break
    return count


def tracking_rms(log: RunLog) -> dict[str, float]:
    """RMS of actual - desired of each tracked output (the log's names) while it is tracked."""
    rms = {}
    for name, (actual, desired, active) in (log.tracking() or {}).items():
        if np.any(active):
            error = actual[active] - desired[active]
            rms[name] = float(np.sqrt(np.mean(error**2)))
    return rms


def walking_metrics(
    log: RunLog,
    com: np.ndarray,
    soles: np.ndarray,
    schedule: GaitSchedule,
    geometry,
    contact_force: float = CONTACT_FORCE,
) -> dict:
    zmp, in_contact = measured_zmp(log, soles, contact_force)
    lo, hi = support_polygon(soles, in_contact, geometry)
    valid = np.isfinite(zmp) & np.isfinite(lo)
    excursion = np.zeros_like(zmp)
    excursion[valid] = np.maximum(0.0, np.maximum(lo[valid] - zmp[valid], zmp[valid] - hi[valid]))
    slip, pitch = stance_slip(soles, in_contact)
    return {
        "steps_scheduled": len(schedule.footsteps),
        "steps_completed": steps_completed(log, soles, in_contact, schedule),
        "distance_walked_m": float(com[-1, 0] - com[0, 0]),
        "com_final_minus_final_midpoint_m": float(com[-1, 0] - schedule.final_midpoint),
        "zmp_excursion_max_m": float(excursion.max()) if excursion.size else 0.0,
        "stance_slip_max_m": slip,
        "stance_sole_pitch_max_rad": pitch,
    }


def evaluate(
    log: RunLog,
    kinematics: LogKinematics,
    schedule: GaitSchedule | None,
    geometry,
    contact_force: float = CONTACT_FORCE,
):
    """The run's metrics: standing drift without a schedule, the walking ones with it;
    `contact_force` [N]: the scenario's contact threshold."""
    if len(log.t) == 0:
        return {}
    com = kinematics.com
    result = {
        "output_rms": tracking_rms(log),
        "relaxed_at_torque_limit_ticks": int(log.diagnostic("relaxed_at_torque_limit").sum()),
        "peak_torque_Nm": dict(zip(log.u_names, np.abs(log.u).max(axis=0).tolist(), strict=True)),
        "com_initial_m": com[0].tolist(),
        "com_final_m": com[-1].tolist(),
    }
    if schedule is None:
        result.update(standing_metrics(com))
    else:
        result.update(
            walking_metrics(log, com, kinematics.soles, schedule, geometry, contact_force)
        )
    return result
