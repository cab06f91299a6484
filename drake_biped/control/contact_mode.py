"""Which soles the controller treats as supporting: the gait schedule, confirmed by the plant.

The schedule says when each foot should lift off and land; the plant's contact results say when
it did. The controller's contact model (eq. 34) holds every supporting sole still, so treating a
foot in the air as supporting (a late touchdown), or a foot on the ground as swinging (an early
one), makes the QP push on nothing or fight the ground. The rules:

- Scheduled single support, swing foot f: single support, unless f is measured on the ground
  (normal force above `contact_force`) in the last part of the swing (phase time past
  `early_fraction` of it): then double support, remembered for the rest of the phase (a bounce
  does not lift the foot again).
- Scheduled double support right after the swing of f: double support once f is measured on the
  ground; until then (a late touchdown) single support, the swing foot aiming slightly below the
  ground at its landing point, for at most `late_timeout`, after which the schedule wins.
- Lift-off and landing are made gentle by a cap on the normal force of the foot about to lift
  (falling to the minimum normal force over the last `unload_time` of double support) and of
  the foot that has just landed (rising from it over `load_time` after its confirmed
  touchdown, early, on time or late).
"""

import dataclasses
import math

import numpy as np

from drake_biped.model_params import LEGS
from drake_biped.planning.gait import GaitSchedule, SupportPhase

BOTH = ("left", "right")
NO_CONFIRMED_STEP = -1
_LEFT, _RIGHT = LEGS  # the foot_wrench's order


@dataclasses.dataclass
class ContactSwitchConfig:
    contact_force: float = 20.0  # measured Fz above which a sole is on the ground [N]
    early_fraction: float = 0.7  # early touchdown counts after this fraction of the swing
    late_timeout: float = 0.3  # the longest the controller waits for a late touchdown [s]
    late_press_depth: float = 0.003  # a late swing foot aims this far below the ground [m]
    unload_time: float = 0.3  # the lifting foot's Fz cap falls over this end of DS [s]
    load_time: float = 0.1  # the landed foot's Fz cap rises over this time after touchdown [s]

    def __post_init__(self):
        for name in ("contact_force", "unload_time", "load_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ContactSwitchConfig.{name} must be positive")
        if not 0 < self.early_fraction < 1:
            raise ValueError("ContactSwitchConfig.early_fraction must be in (0, 1)")
        if self.late_timeout < 0 or self.late_press_depth < 0:
            raise ValueError("ContactSwitchConfig.late_timeout and late_press_depth must be >= 0")


@dataclasses.dataclass(slots=True)  # not frozen: a frozen dataclass's __init__ costs per tick
class ContactDecision:
    stance: tuple[str, ...]  # the soles the QP holds still
    swing: str | None  # the foot whose sole is tracked, if any
    late: bool  # True while waiting for a late touchdown
    confirmed_step: int  # the index of the last single-support phase whose landing is confirmed
    touchdown_time: float  # when that landing was confirmed [s] (the load ramp starts there)
    fz_max: dict[str, float]  # per supporting sole, the normal force cap [N] (inf: none)


def on_ground(foot_wrench: np.ndarray | None, config: ContactSwitchConfig):
    """Per foot, whether its measured normal force says it is on the ground; None without a
    measurement (`foot_wrench`: [Fx, Fz, My] of each leg in LEGS order, FootWrenchSensor's)."""
    if foot_wrench is None:
        return None
    _, fz_left, _, _, fz_right, _ = foot_wrench.tolist()  # Python floats: cheaper
    threshold = config.contact_force
    return {_LEFT: fz_left > threshold, _RIGHT: fz_right > threshold}


def _ramp(fraction: float, low: float, high: float) -> float:
    return low + (high - low) * min(max(fraction, 0.0), 1.0)


def decide(
    schedule: GaitSchedule,
    t: float,
    on_ground: dict[str, bool] | None,
    confirmed_step: int,
    touchdown_time: float,
    config: ContactSwitchConfig,
    weight: float,
    min_normal_force: float,
) -> ContactDecision:
    """The contact decision at time t (see the module docstring).

    Args:
        schedule: the walk.
        t: the time [s].
        on_ground: per foot, whether the plant measures it on the ground; None trusts the
            schedule alone.
        confirmed_step, touchdown_time: the previous decision's (state kept by the caller).
        config: the switching thresholds.
        weight: the robot's weight [N] (the cap's upper end).
        min_normal_force: the QP's minimum normal force [N] (the cap's lower end).
    """
    phase = schedule.phase(t)
    if phase.kind == "single":
        f = phase.swing
        progress = (t - phase.t_start) / phase.duration
        if confirmed_step != phase.index:
            if not (on_ground is not None and on_ground[f] and progress > config.early_fraction):
                return ContactDecision(phase.stance, f, False, confirmed_step, touchdown_time, {})
            confirmed_step, touchdown_time = phase.index, t  # an early touchdown, seen now
        fz_max = dict.fromkeys(BOTH, math.inf)
        fz_max[f] = _ramp((t - touchdown_time) / config.load_time, min_normal_force, weight)
        return ContactDecision(BOTH, None, False, confirmed_step, touchdown_time, fz_max)

    fz_max = dict.fromkeys(BOTH, math.inf)

    previous = schedule.phases[phase.index - 1] if phase.index > 0 else None
    if previous is not None and previous.kind == "single":
        f = previous.swing
        if confirmed_step != previous.index:
            waiting = on_ground is not None and not on_ground[f]
            if waiting and t - phase.t_start < config.late_timeout:
                return ContactDecision(previous.stance, f, True, confirmed_step, touchdown_time, {})
            # Landed now (on time or late), or no measurement / the wait timed out.
            confirmed_step = previous.index
            touchdown_time = t if on_ground is not None else phase.t_start
        # The foot that has just landed takes load gradually from its touchdown.
        fz_max[f] = _ramp((t - touchdown_time) / config.load_time, min_normal_force, weight)
    following = schedule.phases[phase.index + 1] if phase.index + 1 < len(schedule.phases) else None
    if following is not None and following.kind == "single":
        cap = _ramp((phase.t_end - t) / config.unload_time, min_normal_force, weight)
        fz_max[following.swing] = min(fz_max[following.swing], cap)
    return ContactDecision(BOTH, None, False, confirmed_step, touchdown_time, fz_max)


def swing_target(
    schedule: GaitSchedule, t: float, decision: ContactDecision, config: ContactSwitchConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, v, a) of the swing sole [x, z, pitch]: the schedule's, or, while late, its landing
    pose pressed `late_press_depth` into the ground at rest."""
    if not decision.late:
        return schedule.swing_reference(t)
    phase: SupportPhase = schedule.phases[schedule.phase(t).index - 1]
    p = np.array([phase.landing_x, -config.late_press_depth, 0.0])
    return p, np.zeros(3), np.zeros(3)
