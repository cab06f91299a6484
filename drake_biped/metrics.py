"""Figures of merit of a run, computed from its log (never from the controller's own belief)."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from drake_biped.records import RunLog, com_trajectory
from drake_biped.scenario import Scenario


def standing_metrics(com: np.ndarray) -> dict:
    drift = np.linalg.norm(com - com[0], axis=1)
    return {
        "com_drift_max_m": float(drift.max()),
        "com_drift_final_m": float(drift[-1]),
        "com_initial_m": com[0].tolist(),
        "com_final_m": com[-1].tolist(),
    }


def evaluate(scenario: Scenario, plant: MultibodyPlant, log: RunLog) -> dict:
    if len(log.t) == 0:
        return {}
    com = com_trajectory(plant, log.q)
    result = {
        "peak_torque_Nm": dict(zip(log.u_names, np.abs(log.u).max(axis=0).tolist(), strict=True)),
    }
    result.update(standing_metrics(com))
    return result
