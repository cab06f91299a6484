"""Fingerprints of short closed-loop walks: every logged signal of a run, to the last bit.

The loop around the controller tick (sensors, planner, loggers, push injector) is made cheaper
without changing a single simulated number: `tests/test_loop_identity.py` simulates the first
seconds of each recorded scenario and compares the SHA-256 of each logger's samples (times and
data, as bytes) with those recorded by `record` before the change. The recorded runs depend on
Drake's version (its contact solver): one set per version, keyed by it.

    python -m drake_biped.bench.loop_reference   # (re-)records this Drake version's set
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

REFERENCE_FILE = Path(__file__).resolve().parents[2] / "tests" / "data" / "loop_reference.json"
# (scenario file stem, simulated seconds): each controller's walk past its first step changes.
RECORDED = (("zmp_walking", 2.5), ("unified_qp", 2.5), ("nominal_clf_qp", 2.5))
WALL_CLOCK = ("qp_solve_time", "tick_time")  # diagnostics that are wall times, not results


def drake_version() -> str:
    from importlib.metadata import version

    return version("drake")


def digest(times: np.ndarray, data: np.ndarray) -> str:
    """SHA-256 of a log's sample times and data, their bytes in C order."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(times, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(data, dtype=np.float64).tobytes())
    return h.hexdigest()


def fingerprint(stem: str, duration: float) -> dict:
    """{logger name: digest} of the scenario's first `duration` s, and its final state."""
    from drake_biped.bench.controllers import DIAGRAMS
    from drake_biped.run import simulate
    from drake_biped.scenario import load_scenario

    scenario = load_scenario(DIAGRAMS / f"{stem}.yaml")
    scenario = dataclasses.replace(scenario, duration=duration)
    simulation = simulate(scenario, progress=False)
    return {
        "logs": logs_digest(simulation),
        "final_state": [float(x) for x in _final_state(simulation)],
    }


def logs_digest(simulation) -> dict[str, str]:
    """{signal: digest} of a simulation's record (log.npz's arrays: what a user reads)."""
    log = simulation.log
    signals = {
        "state": np.hstack([log.q, log.v]),
        "actuation": log.u,
        "foot_wrench": log.foot_wrench.reshape(len(log.t), -1),
        "diagnostics": _without_tick_time(log.diagnostics),
        "other_contacts": log.other_contacts,
    } | dict(log.extra)
    return {name: digest(log.t, data) for name, data in sorted(signals.items())}


def _without_tick_time(diagnostics: np.ndarray) -> np.ndarray:
    """The diagnostics less their wall-clock entries (the tick's own time differs run to run)."""
    from drake_biped.control.controller_io import DIAGNOSTICS

    keep = [i for i, name in enumerate(DIAGNOSTICS) if name not in WALL_CLOCK]
    return diagnostics[:, keep]


def _final_state(simulation) -> np.ndarray:
    log = simulation.log
    return np.concatenate([log.q[-1], log.v[-1]])


def load(path: Path = REFERENCE_FILE) -> dict:
    return json.loads(Path(path).read_text()) if Path(path).is_file() else {}


def record(path: Path = REFERENCE_FILE) -> dict:
    """Records this Drake version's fingerprints into `path` (the other versions' kept)."""
    reference = load(path)
    reference[drake_version()] = {
        stem: fingerprint(stem, duration) | {"duration": duration} for stem, duration in RECORDED
    }
    path.write_text(json.dumps(reference, indent=1, sort_keys=True) + "\n")
    return reference


if __name__ == "__main__":
    record()
    print(f"recorded drake {drake_version()} into {REFERENCE_FILE}")
